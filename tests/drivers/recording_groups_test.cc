// Grouping inputs into recordings: several drives that do not overlap are refused with a list,
// the same data held twice is read once, and GPS text with times of day only is placed on a date
// only where a dated recording says which.
#include "drivers/recording_groups.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "drivers/drive_log.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;
using testing::TempDir;

constexpr int64_t kT0 = 1711303183000000000LL;  // 2024-03-24 17:59:43 UTC
constexpr int64_t kMs = 1000000LL;
constexpr double kT0TimeOfDay_s = 17 * 3600 + 59 * 60 + 43;

std::string Vnymr() {
  ImuSample s;
  s.yaw_rad = 0.1;
  s.pitch_rad = 0.01;
  s.roll_rad = -0.02;
  s.mag_gauss = Eigen::Vector3d(0.3, 0.1, 0.45);
  s.accel_m_s2 = Eigen::Vector3d(0.1, 0.0, -9.8);
  s.gyro_rad_s = Eigen::Vector3d(0.0, 0.0, 0.01);
  return EncodeVnymr(s);
}

std::string Gga(double time_of_day_s) {
  GpsFix f;
  f.time_of_day_s = time_of_day_s;
  f.lat_deg = 42.3371;
  f.lon_deg = -71.0895;
  f.alt_m = 10;
  f.satellites = 8;
  f.hdop = 1.1;
  return EncodeGga(f);
}

// A drive log of `seconds` s from t0: IMU at 40 Hz, GPS at 1 Hz (when gps).
void WriteLog(const std::string& path, int64_t t0_ns, int seconds, bool imu, bool gps) {
  std::string text = std::string(kDriveLogMagic) + "\n";
  for (int i = 0; i < seconds * 40; ++i) {
    const int64_t t = t0_ns + i * 25 * kMs;
    if (imu) text += FormatTimeNs(t) + " imu " + Vnymr() + "\n";
    if (gps && i % 40 == 0) {
      const double tod = kT0TimeOfDay_s + static_cast<double>(t - kT0) * 1e-9;
      text += FormatTimeNs(t + 100 * kMs) + " gps " + Gga(tod) + "\n";
    }
  }
  std::ofstream(path, std::ios::binary) << text;
}

// GPS as NMEA text with times of day only, one fix a second from tod0_s.
void WriteDatelessNmea(const std::string& path, double tod0_s, int seconds) {
  std::string text;
  for (int i = 0; i < seconds; ++i) text += Gga(tod0_s + i) + "\n";
  std::ofstream(path, std::ios::binary) << text;
}

Status Group(const std::vector<std::string>& paths, RecordingGroups* g, ReadOptions o = {}) {
  return GroupRecordings(paths, o, GroupingOptions(), g);
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

TEST(RecordingGroups, TwoDrivesThatDoNotOverlapAreRefusedWithTheCommandForEach) {
  TempDir dir;
  WriteLog(dir.File("morning.log"), kT0, 20, true, true);
  WriteLog(dir.File("evening.log"), kT0 + 3600'000 * kMs, 30, true, true);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 2u);
  const Status st = RequireOneRecording(g, {dir.path().string()},
                                        {"navfuse", "compare", dir.path().string(), "-o", "out"});
  ASSERT_FALSE(st.ok());
  const std::string& m = st.message();
  EXPECT_EQ(m.substr(0, m.find('\n')),
            dir.path().string() + " holds 2 recordings that do not overlap in time; give one:");
  EXPECT_NE(
      m.find("1. " + dir.File("morning.log") + ": imu 800, gps 20; 2024-03-24 17:59:43 UTC, 20 s"),
      std::string::npos)
      << m;
  EXPECT_NE(m.find("2. " + dir.File("evening.log") + ": imu 1200, gps 30; 2024-03-24 18:59:43 UTC"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("navfuse compare " + dir.File("evening.log") + " -o out"), std::string::npos)
      << m;
  // Given as two files, the same refusal.
  RecordingGroups files;
  ASSERT_TRUE(Group({dir.File("morning.log"), dir.File("evening.log")}, &files).ok());
  EXPECT_EQ(files.recordings.size(), 2u);
}

TEST(RecordingGroups, AnImuLogAndAGpsLogOfOneDriveAreOneRecording) {
  TempDir dir;
  WriteLog(dir.File("imu.log"), kT0, 20, true, false);
  WriteLog(dir.File("gps.log"), kT0 + 500 * kMs, 20, false, true);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  EXPECT_TRUE(RequireOneRecording(g, {dir.path().string()}, {"navfuse"}).ok());
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  EXPECT_EQ(d.imu.size(), 800u);
  EXPECT_EQ(d.gps.size(), 20u);
}

// An IMU CSV in the freecode23 dialect: 40 Hz from kT0 for `seconds` s.
void WriteImuCsv(const std::string& path, int seconds) {
  std::string csv =
      "seq,stamp,elapsed_time,yaw,pitch,roll,mag_x,mag_y,mag_z,accel_x,accel_y,"
      "accel_z,gyro_x,gyro_y,gyro_z\n";
  for (int i = 0; i < seconds * 40; ++i) {
    const double t = 1711303183.0 + i * 0.025;
    char row[256];
    std::snprintf(row, sizeof row,
                  "%d,%.6f,%.4f,5.73,0.57,-1.15,0.3,0.1,0.45,0.1,0,-9.8,0,0,0.01\n", i, t,
                  i * 0.025);
    csv += row;
  }
  std::ofstream(path, std::ios::binary) << csv;
}

TEST(RecordingGroups, ACsvExportOfALogIsReadOnceWithANote) {
  TempDir dir;
  WriteLog(dir.File("drive.log"), kT0, 10, true, false);
  WriteImuCsv(dir.File("drive_imu.csv"), 10);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  ASSERT_EQ(g.recordings[0].parts.size(), 1u);
  EXPECT_EQ(g.recordings[0].parts[0].unit.path, dir.File("drive.log"));
  EXPECT_NE(Joined(g.notes).find("drive_imu.csv holds the same data as drive.log (imu 400, same "
                                 "times): read once, from drive.log (navfuse drive log, the "
                                 "richer format than CSV)"),
            std::string::npos)
      << Joined(g.notes);
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  EXPECT_EQ(d.imu.size(), 400u);
}

TEST(RecordingGroups, ALogTrimmedFromALongerExportIsTheSameData) {
  TempDir dir;
  WriteLog(dir.File("drive.log"), kT0 + 1000 * kMs, 8, true, false);
  WriteImuCsv(dir.File("drive_imu.csv"), 10);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  EXPECT_EQ(g.recordings[0].paths(), std::vector<std::string>{dir.File("drive.log")});
  EXPECT_NE(Joined(g.notes).find("same times where both have data; it covers 2.0 s more"),
            std::string::npos)
      << Joined(g.notes);
  // Other samples in the same span are not a copy: the two files are one recording of both.
  TempDir other;
  WriteLog(other.File("drive.log"), kT0 + 12 * kMs, 8, true, false);
  WriteImuCsv(other.File("drive_imu.csv"), 10);
  RecordingGroups h;
  ASSERT_TRUE(Group({other.path().string()}, &h).ok());
  ASSERT_EQ(h.recordings.size(), 1u);
  EXPECT_EQ(h.recordings[0].parts.size(), 2u);
}

TEST(RecordingGroups, DatelessGpsIsKeptApartUnlessADatedRecordingPlacesIt) {
  TempDir dir;
  WriteLog(dir.File("imu.log"), kT0, 30, true, false);
  // Times of day inside the IMU log's span: placed on its date and read with it.
  WriteDatelessNmea(dir.File("gps.txt"), kT0TimeOfDay_s + 2, 20);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u) << Joined(RecordingLines(g));
  EXPECT_NE(Joined(g.notes).find("gps.txt: GPS with times of day only, placed on 2024-03-24"),
            std::string::npos)
      << Joined(g.notes);
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  EXPECT_EQ(d.gps.size(), 20u);
  EXPECT_NEAR(d.gps.front().t_s, 1711303185.0, 1.0);

  // Hours away from every dated recording: a recording of its own, never merged.
  TempDir apart;
  WriteLog(apart.File("imu.log"), kT0, 30, true, false);
  WriteDatelessNmea(apart.File("gps.txt"), kT0TimeOfDay_s + 7200, 20);
  RecordingGroups h;
  ASSERT_TRUE(Group({apart.path().string()}, &h).ok());
  ASSERT_EQ(h.recordings.size(), 2u);
  EXPECT_TRUE(h.recordings[1].parts[0].dateless);
  EXPECT_NE(Joined(RecordingLines(h)).find("times of day only, from 19:59:43 UTC"),
            std::string::npos)
      << Joined(RecordingLines(h));
  // --date places it: then it is dated, and two recordings that do not overlap.
  ReadOptions dated;
  dated.date = "2024-03-24";
  RecordingGroups k;
  ASSERT_TRUE(Group({apart.path().string()}, &k, dated).ok());
  ASSERT_EQ(k.recordings.size(), 2u);
  EXPECT_FALSE(k.recordings[1].parts[0].dateless);
}

TEST(RecordingGroups, DatelessGpsBesideDatedGpsIsNotRead) {
  TempDir dir;
  WriteLog(dir.File("drive.log"), kT0, 30, true, true);
  WriteDatelessNmea(dir.File("gps.txt"), kT0TimeOfDay_s - 100, 400);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  EXPECT_EQ(g.recordings[0].paths(), std::vector<std::string>{dir.File("drive.log")});
  EXPECT_NE(Joined(g.notes).find("gps.txt: GPS with times of day only; on 2024-03-24 they "
                                 "overlap drive.log, whose GPS has receive times: not read"),
            std::string::npos)
      << Joined(g.notes);
}

TEST(RecordingGroups, DocumentsAndArchivesInAFolderAreOneNoteEach) {
  TempDir dir;
  WriteLog(dir.File("drive.log"), kT0, 5, true, true);
  std::ofstream(dir.File("SOURCE.md"))
      << "# source\n| a, b, c |\n| 1, 2, 3 |\nrecorded by x, y, z\n";
  std::ofstream(dir.File("data.zip"), std::ios::binary) << std::string("PK\x03\x04\x14\0\0\0", 8);
  std::ofstream(dir.File("blob.bin"), std::ios::binary) << std::string("\x01\x02\0\x03", 4);
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.path().string()}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  const std::string notes = Joined(g.notes);
  EXPECT_NE(notes.find("skipped SOURCE.md: text, not a recording"), std::string::npos) << notes;
  EXPECT_EQ(notes.find("--columns"), std::string::npos) << notes;
  EXPECT_NE(notes.find("skipped data.zip: a zip archive; unpack it to read what it holds"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("skipped blob.bin: not a recording navfuse knows"), std::string::npos)
      << notes;
  // Named on its own, an archive is an error that says what to do.
  RecordingGroups z;
  const Status st = Group({dir.File("data.zip")}, &z);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(),
            dir.File("data.zip") + ": a zip archive; unpack it and give the files it holds");
}

TEST(RecordingGroups, AFolderOfDocumentsOnlyIsAnErrorNamingWhatWasSkipped) {
  TempDir dir;
  std::ofstream(dir.File("README.md")) << "# notes, with, commas\n";
  RecordingGroups g;
  const Status st = Group({dir.path().string()}, &g);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), dir.path().string() +
                              ": folder holds no recording navfuse can read (skipped README.md: "
                              "text, not a recording)");
  Drive d;
  const Status read = ReadRecordings({dir.path().string()}, ReadOptions(), &d);
  EXPECT_EQ(read.message(), st.message());
}

TEST(RecordingGroups, ANamedFileWithNoSamplesIsStillOneRecording) {
  TempDir dir;
  std::ofstream(dir.File("nofix.log"))
      << kDriveLogMagic << "\n"
      << FormatTimeNs(kT0) << " gps $GPGGA,175943.000,,,,,0,00,,,M,,M,,*75\n";
  RecordingGroups g;
  ASSERT_TRUE(Group({dir.File("nofix.log")}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u);
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  EXPECT_TRUE(d.imu.empty() && d.gps.empty());
  EXPECT_EQ(d.lines.size(), 1u);
}

TEST(RecordingGroupsReal, FreecodeFolderIsRefusedWithItsThreeRecordings) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23");
  const std::string dir = SharedDataset("nu-s24-freecode23");
  RecordingGroups g;
  ASSERT_TRUE(Group({dir}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 3u) << Joined(RecordingLines(g));
  EXPECT_EQ(g.recordings[0].paths(), (std::vector<std::string>{dir + "/circle/circle_gps.bag",
                                                               dir + "/circle/circle_imu.bag"}));
  EXPECT_EQ(g.recordings[1].paths(), (std::vector<std::string>{dir + "/first_test/town_gps.bag",
                                                               dir + "/first_test/town_imu.csv"}));
  EXPECT_EQ(g.recordings[2].paths(), std::vector<std::string>{dir + "/town/town_gps.bag"});
  const Status st = RequireOneRecording(g, {dir}, {"navfuse", "compare", dir, "-o", "x"});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message().rfind(dir + " holds 3 recordings", 0), 0u) << st.message();
}

TEST(RecordingGroupsReal, FreecodeCircleFolderIsOneRecordingReadOnce) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/circle");
  RecordingGroups g;
  ASSERT_TRUE(Group({SharedDataset("nu-s24-freecode23/circle")}, &g).ok());
  ASSERT_EQ(g.recordings.size(), 1u) << Joined(RecordingLines(g));
  Drive d;
  ASSERT_TRUE(ReadGroupedRecording(&g, 0, ReadOptions(), &d).ok());
  EXPECT_EQ(d.imu.size(), 6001u);
  EXPECT_EQ(d.gps.size(), 147u);
  const std::string notes = Joined(d.notes);
  EXPECT_NE(notes.find("circle_imu.csv holds the same data as circle_imu.bag"), std::string::npos)
      << notes;
  EXPECT_NE(notes.find("circle_gps.csv holds the same data as circle_gps.bag"), std::string::npos)
      << notes;
  EXPECT_NE(notes.find("circle_gps.txt: GPS with times of day only"), std::string::npos) << notes;
}

// Every folder of the datasets gives one recording or a refusal; none is an error but those
// whose only content is unreadable (a bag folder without its data file, the author's results).
TEST(RecordingGroupsReal, EveryDatasetFolderGivesRecordings) {
  if (!testing::SharedDatasetsPresent()) GTEST_SKIP() << "datasets absent";
  for (const auto& e : std::filesystem::recursive_directory_iterator(SharedDataset(""))) {
    if (!e.is_directory() || std::filesystem::exists(e.path() / "metadata.yaml")) continue;
    RecordingGroups g;
    const Status st = Group({e.path().string()}, &g);
    if (e.path().filename() == "author_results") {
      EXPECT_FALSE(st.ok());
      continue;
    }
    ASSERT_TRUE(st.ok()) << e.path() << ": " << st.message();
    EXPECT_GE(g.recordings.size(), 1u) << e.path();
  }
}

}  // namespace
}  // namespace navfuse
