// A recording of several files built from the reads grouping made of each (PendingRead) equals
// reading its files one after the other, the cross-file repairs included: RMC of one file merged
// into the GGA of another, magnetometer messages of one CSV joined to the IMU rows of another.
#include "drivers/pending_read.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/drive_log.h"
#include "drivers/recording.h"
#include "drivers/recording_groups.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;
using testing::TempDir;

constexpr int64_t kT0 = 1711303183000000000LL;  // 2024-03-24 17:59:43 UTC
constexpr int64_t kMs = 1000000LL;
constexpr double kT0TimeOfDay_s = 17 * 3600 + 59 * 60 + 43;

// Equal, or both NaN (a field the record does not have).
void ExpectSame(double a, double b, size_t i) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << i;
}

void ExpectSameDrive(const Drive& a, const Drive& b) {
  ASSERT_EQ(a.lines.size(), b.lines.size());
  for (size_t i = 0; i < a.lines.size(); ++i) {
    EXPECT_EQ(a.lines[i].t_ns, b.lines[i].t_ns) << i;
    EXPECT_EQ(a.lines[i].stream, b.lines[i].stream) << i;
    EXPECT_EQ(a.lines[i].text, b.lines[i].text) << i;
  }
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_EQ(a.imu[i].t_s, b.imu[i].t_s) << i;
    for (int k = 0; k < 3; ++k) {
      ExpectSame(a.imu[i].mag_gauss[k], b.imu[i].mag_gauss[k], i);
      ExpectSame(a.imu[i].gyro_rad_s[k], b.imu[i].gyro_rad_s[k], i);
    }
    ExpectSame(a.imu[i].yaw_rad, b.imu[i].yaw_rad, i);
  }
  ASSERT_EQ(a.gps.size(), b.gps.size());
  for (size_t i = 0; i < a.gps.size(); ++i) {
    EXPECT_EQ(a.gps[i].t_s, b.gps[i].t_s) << i;
    EXPECT_EQ(a.gps[i].lat_deg, b.gps[i].lat_deg) << i;
    ExpectSame(a.gps[i].utc_s, b.gps[i].utc_s, i);
    ExpectSame(a.gps[i].speed_m_s, b.gps[i].speed_m_s, i);
    ExpectSame(a.gps[i].course_deg, b.gps[i].course_deg, i);
  }
  ASSERT_EQ(a.rejects.size(), b.rejects.size());
  for (size_t i = 0; i < a.rejects.size(); ++i) {
    EXPECT_EQ(a.rejects[i].source, b.rejects[i].source) << i;
    EXPECT_EQ(a.rejects[i].line, b.rejects[i].line) << i;
    EXPECT_EQ(a.rejects[i].reason, b.rejects[i].reason) << i;
  }
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.sources, b.sources);
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.comments, b.comments);
  EXPECT_EQ(a.mag_units_found, b.mag_units_found);
  EXPECT_EQ(a.reencoded, b.reencoded);
  EXPECT_EQ(a.no_fix_count, b.no_fix_count);
  EXPECT_EQ(a.ignored_sentences, b.ignored_sentences);
  EXPECT_EQ(a.duplicates_dropped, b.duplicates_dropped);
  EXPECT_EQ(a.time_backwards, b.time_backwards);
}

// The paths grouped into one recording and read from the grouping's reads, against reading them
// one after the other (paths in the order grouping keeps: by path).
void ExpectGroupedReadIsSequentialRead(const std::vector<std::string>& paths) {
  RecordingGroups g;
  ASSERT_TRUE(GroupRecordings(paths, ReadOptions(), GroupingOptions(), &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  ASSERT_EQ(g.recordings[0].parts.size(), paths.size());
  for (const auto& p : g.recordings[0].parts) EXPECT_TRUE(p.pending) << p.unit.path;
  Drive grouped, sequential;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &grouped, false).ok());
  for (const auto& p : g.recordings[0].parts) EXPECT_FALSE(p.pending) << "spent";
  ASSERT_TRUE(ReadRecordings(paths, ReadOptions(), &sequential).ok());
  ExpectSameDrive(grouped, sequential);
}

InputUnit Unit(const std::string& path) { return {path, {path}, false, "", path}; }

std::string Rmc(double time_of_day_s) {
  GpsFix f;
  f.utc_s = 19806 * 86400.0 + time_of_day_s;  // 2024-03-24
  f.time_of_day_s = time_of_day_s;
  f.lat_deg = 42.3371;
  f.lon_deg = -71.0895;
  f.speed_m_s = 3.5;
  f.course_deg = 80;
  return EncodeRmc(f);
}

// IMU and GGA at 40 / 1 Hz in gga.log, the RMC of the same fixes in rmc.log (received 50 ms
// later), 20 s, with one line that goes back in time in each.
void WriteSplitNmea(const TempDir& dir) {
  std::string gga = std::string(kDriveLogMagic) + "\n", rmc = gga;
  ImuSample s;
  s.yaw_rad = 0.1, s.pitch_rad = 0.01, s.roll_rad = -0.02;
  s.mag_gauss = Eigen::Vector3d(0.3, 0.1, 0.45);
  s.accel_m_s2 = Eigen::Vector3d(0.1, 0.0, -9.8);
  s.gyro_rad_s = Eigen::Vector3d(0.0, 0.0, 0.01);
  for (int i = 0; i < 800; ++i) {
    const int64_t t = kT0 + (i == 400 ? 390 : i) * 25 * kMs;
    gga += FormatTimeNs(t) + " imu " + EncodeVnymr(s) + "\n";
    if (i % 40 == 0) {
      GpsFix f;
      f.time_of_day_s = kT0TimeOfDay_s + i / 40;
      f.lat_deg = 42.3371, f.lon_deg = -71.0895, f.alt_m = 10, f.satellites = 8, f.hdop = 1.1;
      gga += FormatTimeNs(t + 100 * kMs) + " gps " + EncodeGga(f) + "\n";
      rmc +=
          FormatTimeNs(t + (i == 400 ? -900 : 150) * kMs) + " gps " + Rmc(f.time_of_day_s) + "\n";
    }
  }
  std::ofstream(dir.File("gga.log"), std::ios::binary) << gga;
  std::ofstream(dir.File("rmc.log"), std::ios::binary) << rmc;
}

TEST(PendingRead, RmcInOneFileMergesIntoGgaOfAnotherAsWhenReadInOrder) {
  TempDir dir;
  WriteSplitNmea(dir);
  ExpectGroupedReadIsSequentialRead({dir.File("gga.log"), dir.File("rmc.log")});
  RecordingGroups g;
  ASSERT_TRUE(GroupRecordings({dir.path().string()}, ReadOptions(), GroupingOptions(), &g).ok());
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  ASSERT_EQ(d.gps.size(), 20u);
  EXPECT_NEAR(d.gps[5].speed_m_s, 3.5, 1e-3);  // merged across the files (knots in RMC)
}

TEST(PendingRead, MagnetometerCsvJoinsImuCsvAsWhenReadInOrder) {
  TempDir dir;
  std::string imu = "stamp,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n";
  std::string mag = "stamp,mag_x,mag_y,mag_z\n";
  for (int i = 0; i < 400; ++i) {
    char row[160];
    std::snprintf(row, sizeof row, "%.3f,0,0,0.01,0.1,0,-9.8\n", 1711303183.0 + i * 0.025);
    imu += row;
    std::snprintf(row, sizeof row, "%.3f,30,10,45\n", 1711303183.004 + i * 0.025);
    mag += row;  // microtesla, converted through the join
  }
  std::ofstream(dir.File("a_imu.csv"), std::ios::binary) << imu;
  std::ofstream(dir.File("b_mag.csv"), std::ios::binary) << mag;
  // A magnetometer-only file has no span of its own, so grouping keeps it apart: appended here.
  PendingRead imu_read, mag_read;
  ASSERT_TRUE(ReadInputUnit(Unit(dir.File("a_imu.csv")), ReadOptions(), &imu_read).ok());
  ASSERT_TRUE(ReadInputUnit(Unit(dir.File("b_mag.csv")), ReadOptions(), &mag_read).ok());
  ASSERT_TRUE(imu_read.Append(std::move(mag_read)));
  const Drive joined = std::move(imu_read).Finish();
  Drive sequential;
  ASSERT_TRUE(
      ReadRecordings({dir.File("a_imu.csv"), dir.File("b_mag.csv")}, ReadOptions(), &sequential)
          .ok());
  ExpectSameDrive(joined, sequential);
  ASSERT_EQ(joined.imu.size(), 400u);
  EXPECT_NEAR(joined.imu[7].mag_gauss.x(), 0.3, 1e-9);
  EXPECT_NE(std::find(joined.notes.begin(), joined.notes.end(),
                      "magnetometer messages joined to 400 IMU messages by nearest time"),
            joined.notes.end());
}

TEST(PendingRead, AReadOfTheSameFileTwiceIsNotAppended) {
  TempDir dir;
  WriteSplitNmea(dir);
  const InputUnit unit = Unit(dir.File("gga.log"));
  PendingRead a, b;
  ASSERT_TRUE(ReadInputUnit(unit, ReadOptions(), &a).ok());
  ASSERT_TRUE(ReadInputUnit(unit, ReadOptions(), &b).ok());
  const size_t lines = a.drive()->lines.size();
  EXPECT_FALSE(a.Append(std::move(b)));
  EXPECT_EQ(a.drive()->lines.size(), lines);
  // A copy finishes as the original does.
  PendingRead copy(a);
  ExpectSameDrive(std::move(copy).Finish(), std::move(a).Finish());
}

TEST(PendingReadReal, FreecodeImuAndGpsCsvsAsWhenReadInOrder) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/first_test");
  const std::string dir = SharedDataset("nu-s24-freecode23/first_test");
  ExpectGroupedReadIsSequentialRead({dir + "/town_gps.csv", dir + "/town_imu.csv"});
}

}  // namespace
}  // namespace navfuse
