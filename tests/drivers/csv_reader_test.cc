// CSV exports in every dialect of ../shared/datasets, the hand-made rostopic and unknown
// dialects in datasets/testdata/csv, and every malformed shape we could think of.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "drivers/readers.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;
using testing::SourcePath;
using testing::TempDir;

constexpr double kDeg = M_PI / 180.0;

Status Read(const std::vector<std::string>& paths, Drive* d, const ReadOptions& o = {}) {
  return ReadRecordings(paths, o, d);
}

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

bool HasNote(const Drive& d, const std::string& part) {
  for (const auto& n : d.notes) {
    if (n.find(part) != std::string::npos) return true;
  }
  return false;
}

std::string Rejects(const Drive& d) {
  std::string s;
  for (const auto& r : d.rejects)
    s += r.source + ":" + std::to_string(r.line) + " " + r.reason + "\n";
  return s;
}

// --- nu-s24-freecode23: flat numeric columns, GPS with a quoted $GPGGA column ---

TEST(CsvReader, FreecodeCircleImuFlatNumeric) {
  const std::string rel = "nu-s24-freecode23/circle/circle_imu.csv";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = Read({SharedDataset(rel)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 6001u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  EXPECT_TRUE(d.reencoded);
  // First row: 1514,1711303183.22736,0,-15.739,0.672,-3.275,0.3535,0.1071,-0.104,0.107,0.545,
  // -9.926,0.000383,0.000857,0.000568 (the *_corr columns are the author's and are ignored).
  const ImuSample& s = d.imu.front();
  EXPECT_NEAR(s.t_s, 1711303183.22736, 1e-6);
  EXPECT_NEAR(s.yaw_rad, -15.739 * kDeg, 1e-9);
  EXPECT_NEAR(s.pitch_rad, 0.672 * kDeg, 1e-9);
  EXPECT_NEAR(s.roll_rad, -3.275 * kDeg, 1e-9);
  EXPECT_NEAR(s.mag_gauss.x(), 0.3535, 1e-9);
  EXPECT_NEAR(s.mag_gauss.z(), -0.104, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.z(), -9.926, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s.x(), 0.000383, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s.z(), 0.000568, 1e-9);
  EXPECT_NE(d.mag_units_found.find("gauss"), std::string::npos);
  EXPECT_NEAR(d.imu.back().t_s - d.imu.front().t_s, 150.0, 0.1);
}

TEST(CsvReader, FreecodeGpsUsesQuotedSentence) {
  const std::string rel = "nu-s24-freecode23/circle/circle_gps.csv";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = Read({SharedDataset(rel)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 147u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  // The sentence is kept exactly as received (no re-encoding).
  ASSERT_FALSE(d.lines.empty());
  EXPECT_EQ(d.lines.front().text,
            "$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,2.0,0000*70");
  const GpsFix& f = d.gps.front();
  EXPECT_NEAR(f.t_s, 1711303183.2333012, 1e-6);
  EXPECT_NEAR(f.lat_deg, 42 + 20.2261 / 60, 1e-9);
  EXPECT_NEAR(f.lon_deg, -(71 + 5.3687 / 60), 1e-9);
  EXPECT_EQ(f.fix_quality, 2);
  EXPECT_EQ(f.satellites, 5);
  EXPECT_DOUBLE_EQ(f.hdop, 2.0);
}

TEST(CsvReader, FreecodeTownDrive) {
  const std::string imu = "nu-s24-freecode23/first_test/town_imu.csv";
  const std::string gps = "nu-s24-freecode23/first_test/town_gps.csv";
  NAVFUSE_REQUIRE_DATASET(imu);
  NAVFUSE_REQUIRE_DATASET(gps);
  Drive d;
  Status st = Read({SharedDataset(imu), SharedDataset(gps)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 26857u);
  EXPECT_EQ(d.gps.size(), 664u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  // Last row of town_imu.csv ends "...,-0.000405,-0.000371,-0.000141" (CRLF).
  EXPECT_NEAR(d.imu.back().gyro_rad_s.z(), -0.000141, 1e-9);
  // A correctly signed drive: the GPS track turns with the gyro.
  HandednessResult h = GpsHandedness(d);
  EXPECT_TRUE(h.decided);
  EXPECT_FALSE(h.mirrored);
  EXPECT_GT(h.correlation, 0.8);
}

// --- nu-f23-muhammadrafikh: bagpy names, quoted covariance tuples, quoted raw with CRLF ---

TEST(CsvReader, BagpyImuWithRawSentence) {
  const std::string rel = "nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = Read({SharedDataset(rel)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 5445u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  // The magnetometer columns are tesla (-2.386e-05); the raw sentence says gauss (-00.2386).
  for (const ImuSample& s : d.imu) {
    ASSERT_GT(s.mag_gauss.norm(), 0.1);
    ASSERT_LT(s.mag_gauss.norm(), 1.0);
  }
  const ImuSample& s = d.imu.front();
  EXPECT_NEAR(s.mag_gauss.x(), -0.2386, 1e-9);
  EXPECT_NEAR(s.yaw_rad, 175.357 * kDeg, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.z(), -9.622, 1e-9);
  // Header stamp 1700075610 s + 96237421 ns.
  EXPECT_NEAR(s.t_s, 1700075610.096237421, 1e-6);
  // The quoted cell's trailing CRLF is not part of the kept sentence.
  EXPECT_EQ(d.lines.front().text,
            "$VNYMR,+175.357,+003.577,-000.379,-00.2386,-00.0146,+00.3129,+00.628,+00.075,"
            "-09.622,-00.000669,-00.000511,+00.000483*60");
}

TEST(CsvReader, BagpyGps) {
  const std::string circles = "nu-f23-muhammadrafikh-circles/data_going_in_circles/gps.csv";
  const std::string driving = "nu-f23-muhammadrafikh-circles/data_driving/gps.csv";
  NAVFUSE_REQUIRE_DATASET(circles);
  NAVFUSE_REQUIRE_DATASET(driving);
  Drive d;
  Status st = Read({SharedDataset(circles)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 85u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  // Header.stamp.secs is UTC seconds of day (69210): the bag's Time column is the receive time.
  EXPECT_NEAR(d.gps.front().t_s, 1700075610.3770156, 1e-6);
  EXPECT_NEAR(d.gps.front().lat_deg, 42.33700180053711, 1e-9);
  EXPECT_NEAR(d.gps.front().lon_deg, -71.08981323242188, 1e-9);
  EXPECT_NEAR(d.gps.front().alt_m, 5.3, 1e-6);
  // The fix time comes from the UTC column "19:13:30", 0.377 s before the receive time.
  EXPECT_NEAR(d.gps.front().time_of_day_s, 19 * 3600 + 13 * 60 + 30, 1e-9);
  EXPECT_NEAR(d.gps.front().utc_s, 1700075610.0, 1e-6);
  Drive d2;
  st = Read({SharedDataset(driving)}, &d2);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d2.gps.size(), 633u);
}

// --- nu-f25-rhoque: no header, blank lines, the sentence split on commas at the row's end ---

TEST(CsvReader, HeaderlessImuRejoinsSentence) {
  const std::string rel = "nu-f25-rhoque-circles/imugoing_in_circles1.csv";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = Read({SharedDataset(rel)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 3086u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  // Re-joined byte for byte; its checksum (6D) checks.
  EXPECT_EQ(d.lines.front().text,
            "$VNYMR,-041.462,-007.306,+000.696,-00.1057,-00.1457,+00.4661,-01.332,-00.125,"
            "-10.367,-00.000398,-00.003449,-00.000442*6D");
  EXPECT_FALSE(d.reencoded);
  // col0 sec 1763553909, col1 nsec 398737029.
  EXPECT_NEAR(d.imu.front().t_s, 1763553909.398737029, 1e-6);
  EXPECT_NEAR(d.imu.front().mag_gauss.z(), 0.4661, 1e-9);
}

TEST(CsvReader, HeaderlessGps) {
  const std::string circles = "nu-f25-rhoque-circles/gpsgoing_in_circles1.csv";
  const std::string driving = "nu-f25-rhoque-circles/gpsdriving1.csv";
  NAVFUSE_REQUIRE_DATASET(circles);
  NAVFUSE_REQUIRE_DATASET(driving);
  Drive d;
  Status st = Read({SharedDataset(circles)}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 80u);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  EXPECT_EQ(d.lines.front().text,
            "$GPGGA,120508.000,4223.4808,N,07108.3354,W,2,7,1.25,7.4,M,-33.7,M,,0000*67");
  EXPECT_NEAR(d.gps.front().t_s, 1763553908.127898931, 1e-6);
  Drive d2;
  st = Read({SharedDataset(driving)}, &d2);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d2.gps.size(), 880u);
  EXPECT_EQ(d2.rejects.size(), 0u) << Rejects(d2);
}

// --- rostopic echo -p (hand-made: no dataset has it) ---

TEST(CsvReader, RostopicNumericWithTeslaMagnetometer) {
  Drive d;
  Status st = Read({SourcePath("datasets/testdata/csv/rostopic_imu.csv")}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 4u) << Rejects(d);
  // field.header.stamp in integer ns wins over %time.
  EXPECT_NEAR(d.imu.front().t_s, 1711303183.22736, 1e-6);
  EXPECT_NEAR(d.imu.front().gyro_rad_s.y(), 0.000857, 1e-12);
  // 3.535e-05 T = 0.3535 G.
  EXPECT_NEAR(d.imu.front().mag_gauss.x(), 0.3535, 1e-9);
  EXPECT_NE(d.mag_units_found.find("tesla"), std::string::npos);
  EXPECT_TRUE(HasNote(d, "rostopic echo -p"));
}

TEST(CsvReader, RostopicStringsQuotedAndSplit) {
  Drive d;
  Status st = Read({SourcePath("datasets/testdata/csv/rostopic_raw.csv")}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  // The third row's sentence is unquoted, split over 13 cells: re-joined at the data column.
  ASSERT_EQ(d.imu.size(), 3u) << Rejects(d);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  EXPECT_EQ(d.lines.back().text,
            "$VNYMR,+175.360,+003.577,-000.380,-00.2393,-00.0172,+00.3129,+00.595,+00.075,"
            "-09.612,-00.001066,+00.000463,-00.000375*65");
}

// --- a dialect we have not seen ---

TEST(CsvReader, UnknownDialectNamesColumnsAndAdvises) {
  const std::string path = SourcePath("datasets/testdata/csv/unknown_dialect.csv");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(path), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("CSV columns not recognised"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("t_unix, wx, wy"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("--columns"), std::string::npos) << st.message();
}

TEST(CsvReader, ColumnMapReadsUnknownDialect) {
  ReadOptions o;
  std::string err = ParseColumnMap(
      "t=t_unix,gyro_x=wx,gyro_y=wy,gyro_z=wz,accel_x=fx,accel_y=fy,accel_z=fz,mag_x=bx,"
      "mag_y=by,mag_z=bz,mag_unit=gauss",
      &o.columns);
  ASSERT_EQ(err, "");
  Drive d;
  Status st = Read({SourcePath("datasets/testdata/csv/unknown_dialect.csv")}, &d, o);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 3u) << Rejects(d);
  EXPECT_NEAR(d.imu[1].t_s, 1711303183.252, 1e-6);
  EXPECT_NEAR(d.imu[1].gyro_rad_s.y(), -0.000397, 1e-12);
  EXPECT_NEAR(d.imu[1].accel_m_s2.z(), -9.913, 1e-12);
  EXPECT_NEAR(d.imu[2].mag_gauss.z(), -0.105, 1e-12);
}

TEST(CsvReader, ColumnMapOnHeaderlessNumbers) {
  TempDir tmp;
  const std::string path = tmp.File("plain.csv");
  Write(path,
        "1711303183.227,42.3371,-71.0894,10.5\n"
        "1711303184.227,42.3372,-71.0895,10.7\n");
  ReadOptions o;
  ASSERT_EQ(ParseColumnMap("t=1,lat=2,lon=col3,alt=4", &o.columns), "");
  Drive d;
  Status st = Read({path}, &d, o);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.gps.size(), 2u) << Rejects(d);
  EXPECT_NEAR(d.gps[1].lat_deg, 42.3372, 1e-9);
  EXPECT_NEAR(d.gps[1].lon_deg, -71.0895, 1e-9);
  EXPECT_NEAR(d.gps[1].alt_m, 10.7, 1e-6);
  // Without the map the same file is an unknown dialect.
  Drive d2;
  st = Read({path}, &d2);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("col1, col2"), std::string::npos) << st.message();
}

TEST(CsvReader, MagUnitAloneKeepsColumnDetection) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  // Microtesla values a magnitude guess would also take as uT; the user says so explicitly.
  Write(path,
        "stamp,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z,mag_x,mag_y,mag_z\n"
        "1711303183.0,0.001,0.002,0.003,0.1,0.5,-9.9,35.35,10.71,-10.4\n");
  ReadOptions o;
  ASSERT_EQ(ParseColumnMap("mag_unit=uT", &o.columns), "");
  Drive d;
  Status st = Read({path}, &d, o);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 1u) << Rejects(d);
  EXPECT_NEAR(d.imu[0].mag_gauss.x(), 0.3535, 1e-9);
  EXPECT_TRUE(HasNote(d, "as given"));
}

// --- robust parsing ---

constexpr const char* kFlatHeader =
    "seq,stamp,yaw,pitch,roll,mag_x,mag_y,mag_z,accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z";

TEST(CsvReader, BomCrlfBlankLinesAndQuotes) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  Write(path,
        std::string("\xEF\xBB\xBF") + kFlatHeader + ",note\r\n" +
            "1,1711303183.0,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003,\"a, \"\"b\"\"\"\r\n"
            "\r\n\r\n" +
            "2,1711303183.025,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.004,plain\r\n");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 2u) << Rejects(d);
  EXPECT_EQ(d.rejects.size(), 0u) << Rejects(d);
  EXPECT_NEAR(d.imu[1].gyro_rad_s.z(), 0.004, 1e-12);
  EXPECT_NEAR(d.imu[0].yaw_rad, 1 * kDeg, 1e-12);
}

TEST(CsvReader, WrongCellCountRejectedWithLine) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  Write(path, std::string(kFlatHeader) + "\n" +
                  "1,1711303183.0,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n"
                  "2,1711303183.025,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002\n"
                  "3,1711303183.05,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003,7\n"
                  "4,1711303183.075,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 2u);
  ASSERT_EQ(d.rejects.size(), 2u) << Rejects(d);
  EXPECT_EQ(d.rejects[0].line, 3);
  EXPECT_NE(d.rejects[0].reason.find("wrong number of cells: 13, expected 14"), std::string::npos)
      << d.rejects[0].reason;
  EXPECT_EQ(d.rejects[1].line, 4);
  EXPECT_EQ(d.rejects[0].source, path);
}

TEST(CsvReader, NonNumericCellRejected) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  Write(path, std::string(kFlatHeader) + "\n" +
                  "1,1711303183.0,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n"
                  "2,1711303183.025,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,abc,0.002,0.003\n"
                  "3,1711303183.05,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 2u);
  ASSERT_EQ(d.rejects.size(), 1u) << Rejects(d);
  EXPECT_EQ(d.rejects[0].line, 3);
  EXPECT_NE(d.rejects[0].reason.find("non-numeric"), std::string::npos) << d.rejects[0].reason;
}

// Columns no role is read from are not parsed as numbers; they count only where they hold a
// sentence, which is then used as in any text column.
TEST(CsvReader, UnreadColumnsCountOnlyAsSentences) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  const std::string sentence = WithChecksum(
      "$VNYMR,+010.000,+001.000,-002.000,+00.3000,+00.1000,-00.1000,+00.100,+00.500,-09.900,"
      "+0.001000,+0.002000,+0.003000");
  Write(path,
        "seq,stamp,note,yaw,pitch,roll,mag_x,mag_y,mag_z,accel_x,accel_y,accel_z,gyro_x,"
        "gyro_y,gyro_z\n"
        "x1,1711303183.0,hello,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n"
        "x2,1711303183.025,\"" +
            sentence +
            "\",1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,"
            "0.003\n");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(d.rejects.empty()) << Rejects(d);
  ASSERT_EQ(d.imu.size(), 2u);
  EXPECT_NEAR(d.imu[0].yaw_rad, 1 * kDeg, 1e-12);   // the row's numbers
  EXPECT_NEAR(d.imu[1].yaw_rad, 10 * kDeg, 1e-12);  // the sentence in the unread column
  ASSERT_EQ(d.lines.size(), 2u);
  EXPECT_EQ(d.lines[1].text, sentence);
}

TEST(CsvReader, TruncatedLastLineRejected) {
  TempDir tmp;
  const std::string path = tmp.File("gps.csv");
  Write(path,
        "seq,stamp,latitude,longitude,gpgga_read\n"
        "1,1711303183.2,42.3,-71.0,\"$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,"
        "-33.8,M,2.0,0000*70\"\n"
        "2,1711303184.2,42.3,-71.0,\"$GPGGA,175944.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,"
        "-33.8,M,2.0,0000*77\"\n"
        "3,1711303185.2,42.3,-71.0,\"$GPGGA,175945.000,4220.2261,N,07");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 2u);
  ASSERT_EQ(d.rejects.size(), 1u) << Rejects(d);
  EXPECT_EQ(d.rejects[0].line, 4);
  EXPECT_NE(d.rejects[0].reason.find("truncated"), std::string::npos) << d.rejects[0].reason;
}

TEST(CsvReader, UnterminatedQuoteDoesNotSwallowTheFile) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  std::string body = std::string(kFlatHeader) + "\n";
  body += "1,1711303183.0,\"1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n";
  for (int i = 0; i < 8; ++i) {
    body += std::to_string(i + 2) + ",1711303183." + std::to_string(i + 1) +
            ",1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,0.003\n";
  }
  Write(path, body);
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 8u) << Rejects(d);
  ASSERT_EQ(d.rejects.size(), 1u) << Rejects(d);
  EXPECT_EQ(d.rejects[0].line, 2);
}

TEST(CsvReader, HeaderlessRowWithoutSentenceRejected) {
  TempDir tmp;
  const std::string path = tmp.File("gps.csv");
  Write(path,
        "1763553908,127898931,GPS1_Frame,42.39,-71.13,$GPGGA,120508.000,4223.4808,N,07108.3354,"
        "W,2,7,1.25,7.4,M,-33.7,M,,0000*67\n\n"
        "1763553909,130387306,GPS1_Frame,42.39,-71.13\n\n"
        "1763553910,127851009,GPS1_Frame,42.39,-71.13,$GPGGA,120510.000,4223.4808,N,07108.3354,"
        "W,2,7,1.25,7.4,M,-33.7,M,,0000*6E\n");
  Drive d;
  Status st = Read({path}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 2u);
  ASSERT_EQ(d.rejects.size(), 1u) << Rejects(d);
  EXPECT_EQ(d.rejects[0].line, 3);
}

TEST(CsvReader, UnusableFilesGiveOneClearError) {
  TempDir tmp;
  struct Case {
    const char* name;
    std::string bytes;
    const char* expect;
  };
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>((i * 7919 + 13) % 256));
  const std::vector<Case> cases = {
      {"empty.csv", "", "empty"},
      {"blank.csv", "\r\n\n  \n", ""},
      {"header_only.csv", std::string(kFlatHeader) + "\r\n", "no data rows"},
      {"garbage.csv", garbage, ""},
  };
  for (const Case& c : cases) {
    const std::string path = tmp.File(c.name);
    Write(path, c.bytes);
    Drive d;
    Status st = Read({path}, &d);
    ASSERT_FALSE(st.ok()) << c.name;
    EXPECT_NE(st.message().find(path), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(c.expect), std::string::npos) << st.message();
    EXPECT_EQ(st.message().find('\n'), std::string::npos) << st.message();
    // Called directly (not through format detection) the CSV reader declines too.
    Drive d2;
    DriveBuilder b(&d2);
    EXPECT_FALSE(ReadCsv(path, ReadOptions{}, &b).ok()) << c.name;
  }
}

TEST(CsvReader, BinaryDataNamedCsvDeclinedByReader) {
  TempDir tmp;
  const std::string path = tmp.File("data.csv");
  Write(path, std::string("seq,stamp\n1,2\n\0\0\x01\x02garbage", 24));
  Drive d;
  DriveBuilder b(&d);
  Status st = ReadCsv(path, ReadOptions{}, &b);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("binary data"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace navfuse
