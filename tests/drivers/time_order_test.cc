// Receive times that go backwards or repeat (issue 8, reading side): the readers keep every
// line as received, order the samples by time, and say where it happened (file and line).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/drive_log.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::TempDir;

constexpr int64_t kT0 = 1711303183000000000LL;
constexpr int64_t kMs = 1000000LL;

std::string Vnymr(double gyro_z) {
  ImuSample s;
  s.yaw_rad = 0.1;
  s.pitch_rad = 0.01;
  s.roll_rad = -0.02;
  s.mag_gauss = Eigen::Vector3d(0.3, 0.1, 0.45);
  s.accel_m_s2 = Eigen::Vector3d(0.1, 0.0, -9.8);
  s.gyro_rad_s = Eigen::Vector3d(0.0, 0.0, gyro_z);
  return EncodeVnymr(s);
}

std::string Gga(double time_of_day_s, double lat_deg) {
  GpsFix f;
  f.time_of_day_s = time_of_day_s;
  f.lat_deg = lat_deg;
  f.lon_deg = -71.0895;
  f.alt_m = 10;
  f.satellites = 8;
  f.hdop = 1.1;
  return EncodeGga(f);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Notes(const Drive& d) {
  std::string s;
  for (const auto& n : d.notes) s += n + "\n";
  return s;
}

bool HasNote(const Drive& d, const std::string& part) {
  return Notes(d).find(part) != std::string::npos;
}

// A drive log (rows from line 3) with a clock step back of 5 s (line 9), an IMU line received
// twice (line 12) and a GPS row sent twice (line 14).
TEST(TimeOrder, DriveLogKeepsEveryLineAndNamesWhereTimeWentBack) {
  TempDir tmp;
  const std::string path = tmp.File("drive.log");
  std::vector<std::pair<int64_t, std::string>> rows;  // (t, "imu ..."/"gps ...")
  for (int i = 0; i < 5; ++i) rows.push_back({kT0 + i * 25 * kMs, "imu " + Vnymr(0.01 * i)});
  rows.push_back({kT0 + 110 * kMs, "gps " + Gga(64783, 42.3371)});
  // From line 9 on the clock reads 5 s earlier.
  for (int i = 5; i < 8; ++i)
    rows.push_back({kT0 + i * 25 * kMs - 5000 * kMs, "imu " + Vnymr(0.01 * i)});
  rows.push_back(rows.back());  // line 12: the same IMU line again
  rows.push_back({kT0 + 1110 * kMs - 5000 * kMs, "gps " + Gga(64784, 42.3372)});
  rows.push_back(rows.back());  // line 14: the same GPS line again
  std::string text = std::string(kDriveLogMagic) + "\n# source: hand-made\n";
  for (const auto& [t, l] : rows) text += FormatTimeNs(t) + " " + l + "\n";
  std::ofstream(path, std::ios::binary) << text;

  Drive d;
  const Status st = ReadRecordings({path}, ReadOptions(), &d);
  ASSERT_TRUE(st.ok()) << st.message();
  // Nothing lost: every line kept in arrival order, every IMU line a sample.
  EXPECT_EQ(d.lines.size(), rows.size());
  EXPECT_EQ(d.imu.size(), 9u);
  for (size_t i = 1; i < d.imu.size(); ++i) EXPECT_LE(d.imu[i - 1].t_s, d.imu[i].t_s);
  EXPECT_EQ(d.gps.size(), 2u);  // the repeated GPS row is one fix
  EXPECT_EQ(d.duplicates_dropped, 1u);
  const std::string again = tmp.File("again.log");
  ASSERT_TRUE(WriteDriveLog(d, again).ok());
  EXPECT_EQ(ReadAll(again), text);
  // Where: file and line of the first step back, per stream, and of the repeated line.
  EXPECT_TRUE(HasNote(d, path + ":9: imu receive time 4.975 s earlier than at line 7 (1 such line"))
      << Notes(d);
  EXPECT_TRUE(HasNote(d, path + ":13: gps receive time 4.000 s earlier than at line 8"))
      << Notes(d);
  EXPECT_TRUE(HasNote(d, path + ":12: imu receive time the same as at line 11")) << Notes(d);
  EXPECT_TRUE(HasNote(d, "samples re-ordered by time, every line kept as received")) << Notes(d);
  EXPECT_TRUE(HasNote(d, "1 repeated GPS rows")) << Notes(d);
}

TEST(TimeOrder, CsvRowsGoingBackAreNamedByLine) {
  TempDir tmp;
  const std::string path = tmp.File("imu.csv");
  std::string text =
      "seq,stamp,yaw,pitch,roll,mag_x,mag_y,mag_z,accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z\n";
  const double stamps[] = {1711303183.0, 1711303183.025, 1711303183.05,
                           1711303181.0, 1711303181.025, 1711303181.025};
  for (int i = 0; i < 6; ++i) {
    char row[200];
    std::snprintf(row, sizeof row, "%d,%.3f,1,2,3,0.3,0.1,-0.1,0.1,0.5,-9.9,0.001,0.002,%.3f\n",
                  i + 1, stamps[i], 0.001 * i);
    text += row;
  }
  std::ofstream(path, std::ios::binary) << text;
  Drive d;
  const Status st = ReadRecordings({path}, ReadOptions(), &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 6u);  // the repeated stamp is kept: its data differ
  EXPECT_EQ(d.lines.size(), 6u);
  EXPECT_TRUE(HasNote(d, path + ":5: imu receive time 2.050 s earlier than at line 4")) << Notes(d);
  EXPECT_TRUE(HasNote(d, path + ":7: imu receive time the same as at line 6")) << Notes(d);
}

TEST(TimeOrder, FilesGivenInAnyOrderAreNotTimeGoingBack) {
  TempDir tmp;
  std::string a = std::string(kDriveLogMagic) + "\n", b = a;
  for (int i = 0; i < 3; ++i) {
    a += FormatTimeNs(kT0 + i * 25 * kMs) + " imu " + Vnymr(0) + "\n";
    b += FormatTimeNs(kT0 + 10000 * kMs + i * 25 * kMs) + " imu " + Vnymr(0) + "\n";
  }
  std::ofstream(tmp.File("a.log"), std::ios::binary) << a;
  std::ofstream(tmp.File("b.log"), std::ios::binary) << b;
  Drive d;
  ASSERT_TRUE(ReadRecordings({tmp.File("b.log"), tmp.File("a.log")}, ReadOptions(), &d).ok());
  EXPECT_EQ(d.imu.size(), 6u);
  EXPECT_FALSE(HasNote(d, "earlier than at line")) << Notes(d);
}

}  // namespace
}  // namespace navfuse
