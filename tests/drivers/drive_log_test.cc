// The drive log, raw text logs, the drive builder (merging, dedupe, ordering, rejects) and the
// dispatch by content, on small files written by the tests.
#include "drivers/drive_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "drivers/drive_builder.h"
#include "drivers/field_picker.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::TempDir;

constexpr const char* kGga =
    "$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,2.0,0000*70";
constexpr const char* kVnymr =
    "$VNYMR,-041.462,-007.306,+000.696,-00.1057,-00.1457,+00.4661,-01.332,-00.125,-10.367,"
    "-00.000398,-00.003449,-00.000442*6D";

using ::navfuse::testing::Slurp;

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string Vnymr(double yaw_deg, double gyro_z) {
  ImuSample s;
  s.yaw_rad = yaw_deg * M_PI / 180;
  s.pitch_rad = 0.01;
  s.roll_rad = -0.02;
  s.mag_gauss = {0.3, 0.1, -0.1};
  s.accel_m_s2 = {0.1, 0.5, -9.9};
  s.gyro_rad_s = {0.0, 0.0, gyro_z};
  return EncodeVnymr(s);
}

std::string Gga(double tod_s, double lat, double lon, int quality = 1) {
  GpsFix f;
  f.time_of_day_s = tod_s;
  f.lat_deg = lat;
  f.lon_deg = lon;
  f.alt_m = 10;
  f.hdop = 1.5;
  f.satellites = 7;
  f.fix_quality = quality;
  return EncodeGga(f);
}

// A small valid drive log: 2 s of 40 Hz IMU, 2 GGA + RMC fixes.
std::string SmallLog() {
  std::string s = std::string(kDriveLogMagic) + "\n# source: test\n";
  int64_t t0 = 1711303183000000000LL;
  for (int i = 0; i < 80; ++i) {
    int64_t t = t0 + i * 25000000LL;
    s += FormatTimeNs(t) + " imu " + Vnymr(i * 0.1, 0.01) + "\n";
    if (i % 40 == 5) {
      double tod = 17 * 3600 + 59 * 60 + 43 + i / 40;
      s += FormatTimeNs(t + 1000) + " gps " + Gga(tod, 42.3371, -71.0895 + i * 1e-6) + "\n";
      GpsFix f;
      f.time_of_day_s = tod;
      f.lat_deg = 42.3371;
      f.lon_deg = -71.0895 + i * 1e-6;
      f.speed_m_s = 5.0;
      f.course_deg = 90.0;
      f.utc_s = 1711303183.0;
      s += FormatTimeNs(t + 2000) + " gps " + EncodeRmc(f) + "\n";
    }
  }
  return s;
}

TEST(TimeNs, FormatAndParse) {
  EXPECT_EQ(FormatTimeNs(1711303183227360000LL), "1711303183.227360000");
  int64_t t;
  ASSERT_TRUE(ParseTimeNs("1711303183.22736", &t));
  EXPECT_EQ(t, 1711303183227360000LL);
  ASSERT_TRUE(ParseTimeNs("12", &t));
  EXPECT_EQ(t, 12000000000LL);
  EXPECT_FALSE(ParseTimeNs("12a", &t));
  EXPECT_FALSE(ParseTimeNs("", &t));
  EXPECT_FALSE(ParseTimeNs(".5", &t));
}

TEST(DriveLog, ReadsAndMergesRmcIntoGga) {
  TempDir dir;
  Write(dir.File("a.log"), SmallLog());
  Drive d;
  ASSERT_TRUE(ReadRecordings({dir.File("a.log")}, {}, &d).ok());
  EXPECT_EQ(d.imu.size(), 80u);
  ASSERT_EQ(d.gps.size(), 2u);
  EXPECT_TRUE(d.rejects.empty());
  EXPECT_NEAR(d.gps[0].speed_m_s, 5.0, 1e-3);
  EXPECT_NEAR(d.gps[0].course_deg, 90.0, 1e-9);
  EXPECT_EQ(d.gps[0].fix_quality, 1);
  EXPECT_NEAR(d.imu[1].t_s - d.imu[0].t_s, 0.025, 1e-6);  // double at 1.7e9 s: ~0.2 us
  // The fix's UTC time: its time of day on the receive day.
  EXPECT_NEAR(d.gps[0].utc_s, 1711303183.0, 1.0);
  EXPECT_EQ(d.lines.size(), 84u);
}

TEST(DriveLog, WriteReadWriteIsByteIdentical) {
  TempDir dir;
  std::string log = SmallLog();
  // A bad line, a comment from `record` and a rejected record without a line of its own.
  log += "1711303185.000000000 imu $VNYMR,1,2*00\n";
  log += "# imu: device gone at 1711303185.1, reopened after 2.0 s\n";
  log += "1711303185.500000000 gps " + Gga(64790, 42.3372, -71.0896) + "\n";
  Write(dir.File("a.log"), log);
  Drive a;
  ASSERT_TRUE(ReadRecordings({dir.File("a.log")}, {}, &a).ok());
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0].line, 2 + 84 + 1);
  ASSERT_TRUE(WriteDriveLog(a, dir.File("b.log")).ok());
  EXPECT_EQ(Slurp(dir.File("b.log")), log);
  a.rejects.push_back({"x.csv", 7, "IMU record with a missing gyro value", "1,2,,4", false});
  ASSERT_TRUE(WriteDriveLog(a, dir.File("c.log")).ok());
  Drive c;
  ASSERT_TRUE(ReadRecordings({dir.File("c.log")}, {}, &c).ok());
  EXPECT_EQ(c.rejects.size(), 2u);
  ASSERT_TRUE(WriteDriveLog(c, dir.File("d.log")).ok());
  EXPECT_EQ(Slurp(dir.File("c.log")), Slurp(dir.File("d.log")));
}

TEST(DriveLog, MalformedLinesAreCountedWithLineNumbers) {
  TempDir dir;
  std::string good = SmallLog();
  std::string bad_cs = std::string(kGga);
  bad_cs[bad_cs.size() - 1] = '1';
  std::string log = good;
  log += "1711303186.000000000 gps " + bad_cs + "\n";                             // checksum
  log += "1711303186.100000000 imu " + std::string(kVnymr).substr(0, 50) + "\n";  // truncated
  log += "1711303186.200000000 imu " + WithChecksum("$VNYMR,1,2,3") + "\n";       // field count
  log += "1711303186.300000000 imu " + WithChecksum("$VNYMR,1,2,3,4,5,6,7,8,9,10,11,x") + "\n";
  log += "1711303186.400000000 imu \x01\x02\xff\xfe garbage\n";     // binary
  log += "not a time imu " + std::string(kVnymr) + "\n";            // bad time
  log += "1711303186.500000000 foo " + std::string(kVnymr) + "\n";  // bad stream
  log += "1711303186.600000000 imu " + std::string(kVnymr) + "\n";  // good again
  Write(dir.File("a.log"), log);
  Drive d;
  ASSERT_TRUE(ReadRecordings({dir.File("a.log")}, {}, &d).ok());
  EXPECT_EQ(d.imu.size(), 81u);
  ASSERT_EQ(d.rejects.size(), 7u);
  int64_t first = 2 + 84 + 1;
  for (size_t i = 0; i < d.rejects.size(); ++i) {
    EXPECT_EQ(d.rejects[i].line, first + static_cast<int64_t>(i)) << d.rejects[i].reason;
    EXPECT_EQ(d.rejects[i].source, dir.File("a.log"));
  }
  EXPECT_NE(d.rejects[0].reason.find("checksum"), std::string::npos);
}

TEST(Recording, UnusableInputsGiveOneClearError) {
  TempDir dir;
  Write(dir.File("empty.log"), "");
  Write(dir.File("garbage.bin"), std::string("\x00\x01\x02\xff\xfe\x80 binary", 14));
  Write(dir.File("words.txt"), "hello\nworld\n");
  Write(dir.File("bad.txt"), "$GPGGA,1,2,3*00\n$VNYMR,1*00\n");
  std::filesystem::create_directory(dir.File("junk"));
  Write(dir.File("junk/readme.md"), "# nothing here\n");
  for (const char* name : {"empty.log", "garbage.bin", "words.txt", "bad.txt", "junk", "none"}) {
    Drive d;
    Status st = ReadRecordings({dir.File(name)}, {}, &d);
    EXPECT_FALSE(st.ok()) << name;
    EXPECT_NE(st.message().find(dir.File(name)), std::string::npos) << st.message();
    EXPECT_EQ(st.message().find('\n'), std::string::npos) << st.message();
  }
  Drive d;
  Status st = ReadRecordings({dir.File("bad.txt")}, {}, &d);
  EXPECT_NE(st.message().find("bad.txt:1:"), std::string::npos) << st.message();
}

TEST(TextLog, WithAndWithoutTimestampsAndBytesForm) {
  TempDir dir;
  std::string timed, untimed;
  for (int i = 0; i < 4; ++i) {
    std::string gga = Gga(64783 + i, 42.3371, -71.0895);
    timed += "1711303183." + std::to_string(100 + i) + " " + gga + "\r\n";
    timed += "1711303183." + std::to_string(200 + i) + ",b'" + std::string(kVnymr) + "\\r\\n'\n";
    untimed += gga + "\n";
    for (int k = 0; k < 40; ++k) untimed += std::string(kVnymr) + "\n";
  }
  Write(dir.File("timed.txt"), timed);
  Write(dir.File("untimed.nmea"), untimed);
  EXPECT_EQ(DetectFormat(dir.File("timed.txt")), Format::kTextLog);
  EXPECT_EQ(DetectFormat(dir.File("untimed.nmea")), Format::kTextLog);
  Drive a;
  ASSERT_TRUE(ReadRecordings({dir.File("timed.txt")}, {}, &a).ok());
  EXPECT_EQ(a.imu.size(), 4u);
  EXPECT_EQ(a.gps.size(), 4u);
  EXPECT_TRUE(a.rejects.empty());
  EXPECT_NEAR(a.gps[0].t_s, 1711303183.100, 1e-6);
  ReadOptions o;
  o.date = "2024-03-24";
  Drive b;
  ASSERT_TRUE(ReadRecordings({dir.File("untimed.nmea")}, o, &b).ok());
  EXPECT_EQ(b.imu.size(), 160u);
  ASSERT_EQ(b.gps.size(), 4u);
  // 2024-03-24 17:59:43 UTC.
  EXPECT_NEAR(b.gps[0].t_s, 1711303183.0, 1e-6);
  EXPECT_NEAR(b.imu[1].t_s - b.imu[0].t_s, 0.025, 1e-6);
}

// A bag export's b'...\r\n' field: the sentence goes into the log without the wrapper, and a
// rejected one is echoed without it.
TEST(DriveBuilder, BytesFormIsUnwrappedInLinesAndRejects) {
  Drive d;
  DriveBuilder b(&d);
  std::string bad = kVnymr;
  bad.replace(bad.size() - 2, 2, "00");
  b.AddSentence(1711303183000000000LL, "b'" + std::string(kVnymr) + "\\r\\n'", {"x.csv", 2});
  b.AddSentence(1711303183025000000LL, "b'" + bad + "\\r\\n'", {"x.csv", 3});
  b.AddSentence(1711303183050000000LL, std::string(kVnymr) + "\\r\\n'", {"x.txt", 1});
  b.Finish();
  ASSERT_EQ(d.imu.size(), 2u);
  ASSERT_EQ(d.lines.size(), 3u);
  EXPECT_EQ(d.lines[0].text, kVnymr);
  EXPECT_EQ(d.lines[1].text, bad);
  EXPECT_EQ(d.lines[2].text, kVnymr);
  ASSERT_EQ(d.rejects.size(), 1u);
  EXPECT_EQ(d.rejects[0].text, bad);
  EXPECT_EQ(d.rejects[0].line, 3);
  // A drive log's line stays byte for byte; only its echo loses the wrapper.
  Drive l;
  DriveBuilder lb(&l);
  lb.AddLogLine(1711303183000000000LL, Stream::kImu, "b'" + bad + "'", {"d.log", 3});
  lb.Finish();
  ASSERT_EQ(l.lines.size(), 1u);
  EXPECT_EQ(l.lines[0].text, "b'" + bad + "'");
  ASSERT_EQ(l.rejects.size(), 1u);
  EXPECT_EQ(l.rejects[0].text, bad);
}

TEST(DriveBuilder, NoFixDuplicatesAndTimeGoingBackwards) {
  Drive d;
  DriveBuilder b(&d);
  SourceRef w{"x", 1};
  int64_t t0 = 1711303183000000000LL;
  b.AddSentence(t0, Gga(64783, 42.3371, -71.0895, 0), w);  // no fix: never a position
  b.AddSentence(t0 + 1000000000LL, Gga(64784, 42.3371, -71.0895), w);
  b.AddSentence(t0 + 1100000000LL, Gga(64784, 42.3371, -71.0895), w);  // repeated row
  b.AddSentence(t0 + 2000000000LL, Gga(64785, 42.3371, -71.0895), w);  // frozen fix: kept
  b.AddSentence(t0 + 500000000LL, Vnymr(1, 0), w);
  b.AddSentence(t0 + 400000000LL, Vnymr(2, 0), w);  // backwards
  b.Finish();
  EXPECT_EQ(d.no_fix_count, 1u);
  EXPECT_EQ(d.gps.size(), 2u);
  EXPECT_EQ(d.duplicates_dropped, 1u);
  for (const auto& f : d.gps) EXPECT_NE(f.lat_deg, 0.0);
  ASSERT_EQ(d.imu.size(), 2u);
  EXPECT_LT(d.imu[0].t_s, d.imu[1].t_s);
  EXPECT_EQ(d.time_backwards, 1u);
}

TEST(DriveBuilder, NumericRecordsAreReencodedAndTeslaDetected) {
  Drive d;
  DriveBuilder b(&d);
  for (int i = 0; i < 10; ++i) {
    ImuSample s;
    s.yaw_rad = 0.1;
    s.pitch_rad = 0;
    s.roll_rad = 0;
    s.mag_gauss = {-2.386e-05, -1.46e-06, 3.129e-05};  // tesla, as bagpy exports hold
    s.accel_m_s2 = {0.628, 0.075, -9.622};
    s.gyro_rad_s = {-0.000669, -0.000511, 0.000483};
    b.AddImu(1700075610000000000LL + i * 25000000LL, s, MagUnit::kAuto, {"imu.csv", i + 2});
  }
  b.Finish();
  ASSERT_EQ(d.imu.size(), 10u);
  EXPECT_NEAR(d.imu[0].mag_gauss.x(), -0.2386, 1e-4);
  EXPECT_TRUE(d.reencoded);
  EXPECT_EQ(d.mag_units_found, "tesla");
  ASSERT_EQ(d.lines.size(), 10u);
  EXPECT_TRUE(ParseSentence(d.lines[0].text));
}

TEST(FieldPicker, KnownDialects) {
  // bagpy: sentence column preferred; rostopic -p: "field." prefix and ns stamps; flat names.
  FieldPicker bagpy(
      {"Time", "Header.seq", "Header.stamp.secs", "Header.stamp.nsecs", "IMU.angular_velocity.x",
       "IMU.angular_velocity.y", "IMU.angular_velocity.z", "IMU.linear_acceleration.x",
       "IMU.linear_acceleration.y", "IMU.linear_acceleration.z", "MagField.magnetic_field.x",
       "MagField.magnetic_field.y", "MagField.magnetic_field.z", "raw"},
      "imu.csv");
  EXPECT_EQ(bagpy.kind(), FieldPicker::Kind::kSentence);
  FieldPicker rostopic({"%time", "field.header.seq", "field.header.stamp", "field.latitude",
                        "field.longitude", "field.altitude", "field.status.status"},
                       "/fix");
  EXPECT_EQ(rostopic.kind(), FieldPicker::Kind::kGpsNumbers);
  FieldPicker flat({"seq", "stamp", "elapsed_time", "yaw", "pitch", "roll", "mag_x", "mag_y",
                    "mag_z", "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"},
                   "imu.csv");
  EXPECT_EQ(flat.kind(), FieldPicker::Kind::kImuNumbers);

  Drive d;
  DriveBuilder b(&d);
  auto num = [](double v) {
    FieldValue f;
    f.number = v;
    return f;
  };
  // rostopic -p: header.stamp in ns; status -1 = no fix.
  rostopic.Add({num(1.7e18), num(1), num(1711303183227360000.0), num(42.3371), num(-71.0895),
                num(10), num(0)},
               0, {"fix.csv", 2}, &b);
  rostopic.Add({num(1.7e18), num(2), num(1711303184227360000.0), num(42.3371), num(-71.0895),
                num(10), num(-1)},
               0, {"fix.csv", 3}, &b);
  flat.Add({num(1), num(1711303183.25), num(0), num(-15.7), num(0.67), num(-3.27), num(0.35),
            num(0.107), num(-0.104), num(0.107), num(0.545), num(-9.926), num(0.000383),
            num(0.000857), num(0.000568)},
           0, {"imu.csv", 2}, &b);
  b.Finish();
  ASSERT_EQ(d.gps.size(), 1u);
  EXPECT_EQ(d.no_fix_count, 1u);
  EXPECT_NEAR(d.gps[0].t_s, 1711303183.22736, 1e-5);
  ASSERT_EQ(d.imu.size(), 1u);
  EXPECT_NEAR(d.imu[0].t_s, 1711303183.25, 1e-6);
  EXPECT_NEAR(d.imu[0].yaw_rad, -15.7 * M_PI / 180, 1e-6);
  EXPECT_EQ(d.mag_units_found, "gauss");
}

// The course's GPS messages as decoded from their .msg files, in both spellings seen in the
// public workspaces (Latitude/UTM_easting/HDOP and latitude/utm_easting/hdop).
TEST(FieldPicker, CourseGpsFieldNames) {
  for (bool capitals : {true, false}) {
    SCOPED_TRACE(capitals);
    auto n = [capitals](std::string lower, std::string upper) { return capitals ? upper : lower; };
    FieldPicker gps(
        {n("header.stamp.sec", "Header.stamp.secs"),
         n("header.stamp.nanosec", "Header.stamp.nsecs"), n("header.frame_id", "Header.frame_id"),
         n("latitude", "Latitude"), n("longitude", "Longitude"), n("altitude", "Altitude"),
         n("utm_easting", "UTM_easting"), n("utm_northing", "UTM_northing"), n("zone", "Zone"),
         n("letter", "Letter"), n("hdop", "HDOP")},
        "/gps gps_driver_msgs/GpsMsg");
    ASSERT_EQ(gps.kind(), FieldPicker::Kind::kGpsNumbers) << gps.Describe();
    auto num = [](double v) {
      FieldValue f;
      f.number = v;
      return f;
    };
    FieldValue frame, letter;
    frame.is_text = letter.is_text = true;
    frame.text = "GPS1_Frame";
    letter.text = "T";
    Drive d;
    DriveBuilder b(&d);
    gps.Add({num(1711303183), num(227360000), frame, num(42.3371), num(-71.0895), num(10.5),
             num(327000.1), num(4689000.2), num(19), letter, num(1.4)},
            0, {"gps", 1}, &b);
    b.Finish();
    ASSERT_EQ(d.gps.size(), 1u);
    EXPECT_NEAR(d.gps[0].t_s, 1711303183.22736, 1e-5);
    EXPECT_NEAR(d.gps[0].lat_deg, 42.3371, 1e-7);
    EXPECT_NEAR(d.gps[0].lon_deg, -71.0895, 1e-7);
    EXPECT_NEAR(d.gps[0].alt_m, 10.5, 1e-9);
    EXPECT_NEAR(d.gps[0].hdop, 1.4, 1e-9);
  }
}

TEST(FieldPicker, ImuAndMagneticFieldTopicsAreJoined) {
  FieldPicker imu({"header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "orientation.x",
                   "orientation.y", "orientation.z", "orientation.w", "angular_velocity.x",
                   "angular_velocity.y", "angular_velocity.z", "linear_acceleration.x",
                   "linear_acceleration.y", "linear_acceleration.z"},
                  "/imu sensor_msgs/Imu");
  FieldPicker mag({"header.stamp.sec", "header.stamp.nanosec", "magnetic_field.x",
                   "magnetic_field.y", "magnetic_field.z"},
                  "/mag sensor_msgs/MagneticField");
  EXPECT_EQ(imu.kind(), FieldPicker::Kind::kImuNumbers);
  EXPECT_EQ(mag.kind(), FieldPicker::Kind::kMagNumbers);
  Drive d;
  DriveBuilder b(&d);
  auto num = [](double v) {
    FieldValue f;
    f.number = v;
    return f;
  };
  FieldValue frame;
  frame.is_text = true;
  frame.text = "imu";
  // Quaternion for yaw 90 deg about z.
  imu.Add({num(1711303183), num(0), frame, num(0), num(0), num(std::sqrt(0.5)), num(std::sqrt(0.5)),
           num(0), num(0), num(0.1), num(0.1), num(0.2), num(-9.8)},
          0, {"bag /imu", 1}, &b);
  mag.Add({num(1711303183), num(10000000), num(3e-5), num(1e-5), num(-2e-5)}, 0, {"bag /mag", 1},
          &b);
  b.Finish();
  ASSERT_EQ(d.imu.size(), 1u);
  EXPECT_NEAR(d.imu[0].mag_gauss.x(), 0.3, 1e-4);
  EXPECT_NEAR(d.imu[0].yaw_rad, M_PI / 2, 1e-4);
}

TEST(FieldPicker, ColumnMapForAnUnknownDialect) {
  ColumnMap m;
  ASSERT_EQ(ParseColumnMap("t=T,gyro_x=wx,gyro_y=wy,gyro_z=wz,accel_x=ax,accel_y=ay,accel_z=az,"
                           "mag_x=bx,mag_y=by,mag_z=bz,mag_unit=tesla",
                           &m),
            "");
  EXPECT_EQ(m.mag_unit, MagUnit::kTesla);
  EXPECT_NE(ParseColumnMap("bogus=1", &m), "");
  EXPECT_NE(ParseColumnMap("gyro_x", &m), "");
  FieldPicker p({"T", "wx", "wy", "wz", "ax", "ay", "az", "bx", "by", "bz"}, "x.csv", &m);
  EXPECT_EQ(p.kind(), FieldPicker::Kind::kImuNumbers);
  FieldPicker unknown({"T", "wx", "wy", "wz", "ax", "ay", "az", "bx", "by", "bz"}, "x.csv");
  EXPECT_EQ(unknown.kind(), FieldPicker::Kind::kNothing);
}

// A window keeps what was received in [t0, t1): samples, fixes and lines alike.
TEST(DriveWindow, KeepsWhatWasReceivedInTheWindow) {
  Drive d;
  for (int i = 0; i < 10; ++i) {
    ImuSample x;
    x.t_s = 100.0 + i;
    d.imu.push_back(x);
    GpsFix f;
    f.t_s = 100.5 + i;
    d.gps.push_back(f);
    d.lines.push_back({static_cast<int64_t>((100.0 + i) * 1e9), Stream::kImu, "imu"});
    d.lines.push_back({static_cast<int64_t>((100.5 + i) * 1e9), Stream::kGps, "gps"});
  }
  d.sources = {"a.log"};
  const Drive w = DriveWindow(d, 103.0, 106.0);
  ASSERT_EQ(w.imu.size(), 3u);
  EXPECT_EQ(w.imu.front().t_s, 103.0);
  EXPECT_EQ(w.imu.back().t_s, 105.0);
  ASSERT_EQ(w.gps.size(), 3u);
  EXPECT_EQ(w.gps.front().t_s, 103.5);
  EXPECT_EQ(w.gps.back().t_s, 105.5);
  EXPECT_EQ(w.lines.size(), 6u);
  EXPECT_EQ(w.sources, d.sources);
  EXPECT_TRUE(DriveWindow(d, 200.0, 300.0).imu.empty());
}

}  // namespace
}  // namespace navfuse
