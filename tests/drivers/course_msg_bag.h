// Test helper: ROS 2 bags with the course's own message layouts (as in public EECE5554
// workspaces) under package names navfuse has no built-in definition for, and the .msg files
// that describe them, laid out as a colcon workspace (ws/src/<pkg>/msg/Name.msg).
//   imu_msg/IMUmsg:          header, string raw ($VNYMR), sensor_msgs/Imu imu,
//                            sensor_msgs/MagneticField mag_field
//   gps_driver_msgs/GpsMsg:  header, latitude, longitude, altitude, utm_easting, utm_northing,
//                            uint8 zone, string letter, hdop (decoded fields only)
//   gps_driver_msgs/GpsGgaMsg: the same and string gpgga_read
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/drivers/cdr_test_util.h"
#include "tests/drivers/db3_test_util.h"

namespace navfuse::testing {

constexpr int64_t kCourseT0Ns = 1763553910000000000;
constexpr int kCourseImuCount = 200;  // 5 s at 40 Hz
constexpr int kCourseGpsCount = 5;    // 1 Hz
constexpr double kCourseGyroZ = 0.0123;

// ROS 2 .msg syntax as users write it: comments, a constant, a default value, a bounded
// string, "Header" and "pkg/msg/Type" spellings.
inline const char kImuMsgText[] =
    "# VN-100 sample as the driver publishes it\n"
    "Header header            # host receive time\n"
    "string raw               # the $VNYMR line as received\n"
    "sensor_msgs/Imu imu\n"
    "sensor_msgs/msg/MagneticField mag_field\n"
    "uint8 MODE_ASCII=1       # a constant: not serialized\n";
inline const char kGpsMsgFields[] =
    "std_msgs/Header header\n"
    "float64 latitude\n"
    "float64 longitude\n"
    "float64 altitude 0.0     # default value (ROS 2)\n"
    "float64 utm_easting\n"
    "float64 utm_northing\n"
    "uint8 zone\n"
    "string<=2 letter\n"
    "float64 hdop\n";

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// src/<pkg>/msg/<Name>.msg for the three course types.
inline void WriteCourseMsgFiles(const std::filesystem::path& src) {
  WriteText(src / "imu_msg" / "msg" / "IMUmsg.msg", kImuMsgText);
  WriteText(src / "gps_driver_msgs" / "msg" / "GpsMsg.msg", kGpsMsgFields);
  WriteText(src / "gps_driver_msgs" / "msg" / "GpsGgaMsg.msg",
            std::string(kGpsMsgFields) + "string gpgga_read\n");
}

inline std::string CourseVnymr(int i) {
  char body[160];
  std::snprintf(body, sizeof body,
                "VNYMR,%+08.3f,-007.302,+000.690,-00.1044,-00.1471,+00.4662,-01.305,-00.128,"
                "-10.355,+00.000058,+00.000441,%+010.6f",
                -41.0 + 0.1 * i, kCourseGyroZ);
  return WithChecksum(body);
}

inline std::string CourseGga(int i) {
  char body[128];
  std::snprintf(body, sizeof body,
                "GPGGA,1205%02d.000,4223.4808,N,07108.3354,W,1,08,1.25,7.4,M,-33.7,M,,", 10 + i);
  return WithChecksum(body);
}

inline int64_t CourseImuTimeNs(int i) { return kCourseT0Ns + int64_t(i) * 25000000; }
inline int64_t CourseGpsTimeNs(int i) { return kCourseT0Ns + int64_t(i) * 1000000000 + 130000000; }

inline void PutHeader(CdrWriter* w, int64_t t_ns, const std::string& frame) {
  w->Header(static_cast<int32_t>(t_ns / 1000000000), static_cast<uint32_t>(t_ns % 1000000000),
            frame);
}

// sensor_msgs/Imu then sensor_msgs/MagneticField, gyro z = kCourseGyroZ, level at rest.
inline void PutImuAndMag(CdrWriter* w, int64_t t_ns) {
  PutHeader(w, t_ns, "imu");
  w->F64(0.0).F64(0.0).F64(0.0).F64(1.0);  // orientation
  for (int k = 0; k < 9; ++k) w->F64(0.0);
  w->F64(0.0).F64(0.0).F64(kCourseGyroZ);
  for (int k = 0; k < 9; ++k) w->F64(0.0);
  w->F64(0.1).F64(-0.2).F64(-9.8);
  for (int k = 0; k < 9; ++k) w->F64(0.0);
  PutHeader(w, t_ns, "imu");
  w->F64(2.0e-5).F64(-1.0e-5).F64(4.0e-5);  // tesla
  for (int k = 0; k < 9; ++k) w->F64(0.0);
}

inline std::vector<uint8_t> CourseImuMessage(int i) {
  CdrWriter w;
  PutHeader(&w, CourseImuTimeNs(i), "imu");
  w.Str(CourseVnymr(i));
  PutImuAndMag(&w, CourseImuTimeNs(i));
  return w.bytes();
}

inline std::vector<uint8_t> CourseGpsMessage(int i, bool with_gga) {
  CdrWriter w;
  PutHeader(&w, CourseGpsTimeNs(i), "gps");
  w.F64(42.39134667 + 1e-5 * i).F64(-71.13892333).F64(7.4).F64(322000.0).F64(4695000.0);
  w.U8(19).Str("T").F64(1.25);
  if (with_gga) w.Str(CourseGga(i));
  return w.bytes();
}

// A .db3 with /imu (imu_msg/msg/IMUmsg) and /gps (gps_driver_msgs/msg/GpsMsg, or GpsGgaMsg with
// the raw sentence when with_gga).
inline void WriteCourseDb3(const std::filesystem::path& path, bool with_gga) {
  std::filesystem::create_directories(path.parent_path());
  Db3Writer w(path.string());
  w.Topic(1, "/imu", "imu_msg/msg/IMUmsg");
  w.Topic(2, "/gps", with_gga ? "gps_driver_msgs/msg/GpsGgaMsg" : "gps_driver_msgs/msg/GpsMsg");
  w.Exec("BEGIN");
  for (int i = 0; i < kCourseImuCount; ++i) {
    w.Message(1, CourseImuTimeNs(i), CourseImuMessage(i));
    if (i % 40 == 0) w.Message(2, CourseGpsTimeNs(i / 40), CourseGpsMessage(i / 40, with_gga));
  }
  w.Exec("COMMIT");
}

}  // namespace navfuse::testing
