// MATLAB table objects in MAT v5 files (drivers/mat_table.h): the rahulkumar recordings (IMU and
// GPS tables with string, categorical and numeric columns, GPS stamps in UTC seconds of day) and
// a tiny table file whose bytes are written here from the format.
#include "drivers/mat_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;
using testing::TempDir;

const char* const kCircle = "nu-f22-rahulkumar/imucircle1.mat";
const char* const kDriveImu = "nu-f22-rahulkumar/imudriving1.mat";
const char* const kDriveGps = "nu-f22-rahulkumar/gpsdriving1.mat";

bool HasNote(const Drive& d, const std::string& part) {
  for (const auto& n : d.notes)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

struct Range {
  double lo = 1e300, hi = -1e300;
  void Add(double x) { lo = std::min(lo, x), hi = std::max(hi, x); }
};

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(MatTable, RahulkumarCirclesImu) {
  NAVFUSE_REQUIRE_DATASET(kCircle);
  Drive d;
  Status st = ReadRecordings({SharedDataset(kCircle)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 5106u);
  EXPECT_EQ(d.rejects.size(), 0u);
  EXPECT_TRUE(d.gps.empty());
  // Header stamp of row 1: 1666659255.039156675 (2022-10-25 00:54:15 UTC).
  EXPECT_NEAR(d.imu.front().t_s, 1666659255.039, 0.01);
  EXPECT_NEAR(d.imu.back().t_s - d.imu.front().t_s, 127.6, 0.5);
  // Row 1 raw sentence: mag +00.1317,+00.3193,+00.5806; accel -00.183,+00.149,-09.799;
  // gyro -00.000315,+00.001588,+00.000047.
  EXPECT_NEAR(d.imu.front().mag_gauss.x(), 0.1317, 1e-6);
  EXPECT_NEAR(d.imu.front().accel_m_s2.z(), -9.799, 1e-6);
  EXPECT_NEAR(d.imu.front().gyro_rad_s.y(), 0.001588, 1e-9);
  Range gyro, mag_norm;
  std::vector<double> az;
  for (const ImuSample& s : d.imu) {
    gyro.Add(s.gyro_rad_s.cwiseAbs().maxCoeff());
    mag_norm.Add(s.mag_gauss.norm());
    az.push_back(s.accel_m_s2.z());
  }
  EXPECT_LT(gyro.hi, 3.0);  // rad/s (deg/s would reach tens)
  EXPECT_GT(gyro.hi, 0.1);  // the car turned
  EXPECT_NEAR(Median(az), -9.8, 0.3);
  // Gauss: |m| about 0.5 (tesla would be 5e-5, microtesla 50).
  EXPECT_GT(mag_norm.lo, 0.1);
  EXPECT_LT(mag_norm.hi, 1.5);
  EXPECT_NE(d.mag_units_found.find("gauss"), std::string::npos) << d.mag_units_found;
  EXPECT_TRUE(HasNote(d, "UTC-04:00")) << "zone of the 'time' column";
}

TEST(MatTable, RahulkumarDrivingImuAndGpsLineUp) {
  NAVFUSE_REQUIRE_DATASET(kDriveImu);
  NAVFUSE_REQUIRE_DATASET(kDriveGps);
  Drive imu_only, gps_only, both;
  ASSERT_TRUE(ReadRecordings({SharedDataset(kDriveImu)}, ReadOptions{}, &imu_only).ok());
  Status st = ReadRecordings({SharedDataset(kDriveGps)}, ReadOptions{}, &gps_only);
  ASSERT_TRUE(st.ok()) << st.message();
  st = ReadRecordings({SharedDataset(kDriveImu), SharedDataset(kDriveGps)}, ReadOptions{}, &both);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(imu_only.imu.size(), 17282u);
  EXPECT_EQ(imu_only.rejects.size(), 0u);
  EXPECT_EQ(both.imu.size(), imu_only.imu.size());
  // 432 rows, one a second: the fix repeats while the car stands, but the times differ.
  EXPECT_EQ(gps_only.gps.size(), 432u);
  EXPECT_EQ(gps_only.rejects.size(), 0u);
  EXPECT_EQ(both.gps.size(), gps_only.gps.size());

  // GPS row 1: Latitude 42.337095, Longitude -71.0894733, Altitude 14.5; stamp 3892 s of day
  // (01:04:52 UTC), received 2022/10/24/21:04:52.531255 local = 1666659892.531 Unix.
  const GpsFix& f = gps_only.gps.front();
  EXPECT_NEAR(f.lat_deg, 42.337095, 1e-6);
  EXPECT_NEAR(f.lon_deg, -71.0894733, 1e-6);
  EXPECT_NEAR(f.alt_m, 14.5, 0.05);
  EXPECT_NEAR(f.t_s, 1666659892.531, 0.01);
  EXPECT_NEAR(f.time_of_day_s, 3892.0, 0.01);
  EXPECT_TRUE(HasNote(gps_only, "UTC seconds of day")) << "GPS stamp explained";

  // Time alignment: every fix inside the IMU span, and the fix time of day equals the IMU
  // clock's UTC of day at the receive time less a lag under a second.
  const double t0 = both.imu.front().t_s, t1 = both.imu.back().t_s;
  EXPECT_NEAR(t0, 1666659892.38, 0.05);
  std::vector<double> lag;
  for (const GpsFix& g : both.gps) {
    EXPECT_GE(g.t_s, t0);
    EXPECT_LE(g.t_s, t1 + 1.0);
    lag.push_back(std::fmod(g.t_s, 86400.0) - g.time_of_day_s);
  }
  EXPECT_GT(Median(lag), 0.0);
  EXPECT_LT(Median(lag), 1.0);

  Range gyro;
  std::vector<double> az, mag;
  for (const ImuSample& s : both.imu) {
    gyro.Add(s.gyro_rad_s.cwiseAbs().maxCoeff());
    az.push_back(s.accel_m_s2.z());
    mag.push_back(s.mag_gauss.norm());
  }
  EXPECT_LT(gyro.hi, 3.0);
  EXPECT_NEAR(Median(az), -9.8, 0.3);
  EXPECT_GT(Median(mag), 0.1);
  EXPECT_LT(Median(mag), 0.8);
}

// --- a table file written byte by byte ---

class Bytes {
 public:
  Bytes& U8(uint8_t v) {
    s_.push_back(static_cast<char>(v));
    return *this;
  }
  Bytes& U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) U8(static_cast<uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes& U64(uint64_t v) {
    U32(static_cast<uint32_t>(v));
    return U32(static_cast<uint32_t>(v >> 32));
  }
  Bytes& F64(double d) {
    uint64_t b;
    std::memcpy(&b, &d, 8);
    return U64(b);
  }
  Bytes& Raw(const std::string& r) {
    s_ += r;
    return *this;
  }
  Bytes& Pad8() {
    while (s_.size() % 8) U8(0);
    return *this;
  }
  const std::string& str() const { return s_; }
  size_t size() const { return s_.size(); }

 private:
  std::string s_;
};

constexpr uint32_t kMiInt8 = 1, kMiUint8 = 2, kMiInt32 = 5, kMiUint32 = 6, kMiDouble = 9,
                   kMiUint64 = 13, kMiMatrix = 14, kMiUtf8 = 16;

std::string Element(uint32_t type, const std::string& data) {
  Bytes b;
  b.U32(type).U32(static_cast<uint32_t>(data.size())).Raw(data).Pad8();
  return b.str();
}

// An miMATRIX: flags, dims, name, then `body` (the class's own elements).
std::string Matrix(int cls, std::vector<uint32_t> dims, const std::string& name,
                   const std::string& body) {
  Bytes flags, d;
  flags.U32(static_cast<uint32_t>(cls)).U32(0);
  for (uint32_t x : dims) d.U32(x);
  return Element(kMiMatrix, Element(kMiUint32, flags.str()) + Element(kMiInt32, d.str()) +
                                Element(kMiInt8, name) + body);
}

std::string DoubleColumn(const std::vector<double>& v) {
  Bytes b;
  for (double x : v) b.F64(x);
  return Matrix(6, {static_cast<uint32_t>(v.size()), 1}, "", Element(kMiDouble, b.str()));
}

std::string CharRow(const std::string& s) {
  return Matrix(4, {1, static_cast<uint32_t>(s.size())}, "", Element(kMiUtf8, s));
}

std::string ObjectRef(uint32_t object_id, uint32_t class_id) {
  Bytes b;
  b.U32(0xDD000000u).U32(2).U32(1).U32(1).U32(object_id).U32(class_id);
  return Matrix(13, {6, 1}, "", Element(kMiUint32, b.str()));
}

std::string Opaque(const std::string& name, const std::string& cls, const std::string& inner) {
  Bytes flags;
  flags.U32(17).U32(0);
  return Element(kMiMatrix, Element(kMiUint32, flags.str()) + Element(kMiInt8, name) +
                                Element(kMiInt8, "MCOS") + Element(kMiInt8, cls) + inner);
}

// A table "T" of 4 rows: a MATLAB string column "time" (local wall clock, UTC-5), ROS-flattened
// header stamps and IMU and MagField columns, as MATLAB's rosbag tools export them.
std::string TinyTableFile() {
  const std::vector<double> secs = {1700000000, 1700000000, 1700000000, 1700000000};
  const std::vector<double> nsecs = {0, 25e6, 50e6, 75e6};
  const char* times[] = {"2023/11/14/17:13:20.000000", "2023/11/14/17:13:20.025000",
                         "2023/11/14/17:13:20.050000", "2023/11/14/17:13:20.075000"};
  std::vector<std::string> names = {"time",
                                    "Headerstampsecs",
                                    "Headerstampnsecs",
                                    "IMUangular_velocityx",
                                    "IMUangular_velocityy",
                                    "IMUangular_velocityz",
                                    "IMUlinear_accelerationx",
                                    "IMUlinear_accelerationy",
                                    "IMUlinear_accelerationz",
                                    "MagFieldmagnetic_fieldx",
                                    "MagFieldmagnetic_fieldy",
                                    "MagFieldmagnetic_fieldz"};
  // Data cell: the string column as object 2 (class 2), then numbers.
  std::string data = ObjectRef(2, 2) + DoubleColumn(secs) + DoubleColumn(nsecs);
  const double cols[9][4] = {
      {0.01, 0.02, 0.03, 0.04}, {0, 0, 0, 0},         {-0.1, -0.1, -0.1, -0.1},
      {0.1, 0.1, 0.1, 0.1},     {0.2, 0.2, 0.2, 0.2}, {-9.8, -9.8, -9.8, -9.8},
      {0.2, 0.2, 0.2, 0.2},     {0.1, 0.1, 0.1, 0.1}, {0.4, 0.4, 0.4, 0.4}};
  for (const auto& c : cols) data += DoubleColumn({c[0], c[1], c[2], c[3]});
  std::string varnames;
  for (const std::string& n : names) varnames += CharRow(n);

  // The string object's saved form: version, ndims, dims, lengths, UTF-16 packed in uint64.
  Bytes str;
  str.U64(1).U64(2).U64(4).U64(1);
  std::string utf16;
  for (const char* t : times) {
    str.U64(std::strlen(t));
    for (const char* p = t; *p; ++p) utf16 += std::string{*p, '\0'};
  }
  while (utf16.size() % 8) utf16.push_back('\0');
  str.Raw(utf16);
  const std::string any =
      Matrix(15, {1, static_cast<uint32_t>(str.size() / 8)}, "", Element(kMiUint64, str.str()));

  // Metadata: names 1 data, 2 varnames, 3 nrows, 4 table, 5 any, 6 string.
  Bytes names_b;
  for (const char* n : {"data", "varnames", "nrows", "table", "any", "string"})
    names_b.Raw(n).U8(0);
  names_b.Pad8();
  Bytes seg1, seg2, seg3, seg4, seg5;
  seg1.U32(0).U32(0).U32(0).U32(0).U32(0).U32(4).U32(0).U32(0).U32(0).U32(6).U32(0).U32(0);
  seg2.U32(0).U32(0).U32(1).U32(5).U32(1).U32(0);  // object 2: any -> cell 2
  seg3.U32(0).U32(0).U32(0).U32(0).U32(0).U32(0);
  seg3.U32(1).U32(0).U32(0).U32(0).U32(1).U32(1);  // object 1: table, seg4 entry 1
  seg3.U32(2).U32(0).U32(0).U32(1).U32(0).U32(2);  // object 2: string, seg2 entry 1
  seg4.U32(0).U32(0).U32(3).U32(1).U32(1).U32(1).U32(2).U32(1).U32(2).U32(3).U32(1).U32(3);
  seg5.U32(0).U32(0);
  const uint32_t o0 = 40 + static_cast<uint32_t>(names_b.size());
  const uint32_t o1 = o0 + static_cast<uint32_t>(seg1.size());
  const uint32_t o2 = o1 + static_cast<uint32_t>(seg2.size());
  const uint32_t o3 = o2 + static_cast<uint32_t>(seg3.size());
  const uint32_t o4 = o3 + static_cast<uint32_t>(seg4.size());
  const uint32_t o5 = o4 + static_cast<uint32_t>(seg5.size());
  Bytes meta;
  meta.U32(4).U32(6).U32(o0).U32(o1).U32(o2).U32(o3).U32(o4).U32(o5).U32(0).U32(0);
  meta.Raw(names_b.str() + seg1.str() + seg2.str() + seg3.str() + seg4.str() + seg5.str());
  Bytes nrows;
  nrows.F64(4);
  const std::string cells =
      Matrix(9, {static_cast<uint32_t>(meta.size()), 1}, "", Element(kMiUint8, meta.str())) +
      Element(kMiMatrix, "") + any + Matrix(1, {1, static_cast<uint32_t>(names.size())}, "", data) +
      Matrix(1, {1, static_cast<uint32_t>(names.size())}, "", varnames) +
      Matrix(6, {1, 1}, "", Element(kMiDouble, nrows.str()));
  const std::string wrapper = Opaque("", "FileWrapper__", Matrix(1, {6, 1}, "", cells));
  Bytes field_len;
  field_len.U32(5);
  const std::string mcos = Matrix(
      2, {1, 1}, "",
      Element(kMiInt32, field_len.str()) + Element(kMiInt8, std::string("MCOS\0", 5)) + wrapper);
  Bytes ws;
  ws.U8(0).U8(1).Raw("IM").U32(0).Raw(mcos);
  const std::string workspace =
      Matrix(9, {1, static_cast<uint32_t>(ws.size())}, "", Element(kMiUint8, ws.str()));

  const std::string var = Opaque("T", "table", ObjectRef(1, 1));
  std::string header = "MATLAB 5.0 MAT-file, written by navfuse mat_table_test";
  header.resize(116, ' ');
  Bytes file;
  file.Raw(header).U64(128 + var.size()).U8(0).U8(1).Raw("IM");
  file.Raw(var).Raw(workspace);
  return file.str();
}

TEST(MatTable, TinyHandWrittenTable) {
  const std::string bytes = TinyTableFile();
  std::vector<MatTable> tables;
  Status st = ParseMatTables(bytes, "tiny.mat", MatTableOptions{}, &tables);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(tables.size(), 1u);
  const MatTable& t = tables[0];
  EXPECT_EQ(t.var, "T");
  EXPECT_EQ(t.rows, 4u);
  ASSERT_EQ(t.columns.size(), 12u);
  EXPECT_EQ(t.columns[1].name, "Header.stamp.secs");
  EXPECT_EQ(t.columns[3].name, "IMU.angular_velocity.x");
  EXPECT_EQ(t.columns[11].name, "MagField.magnetic_field.z");
  // "time" was text; with the zone found against the stamps it is Unix seconds.
  ASSERT_EQ(t.columns[0].numbers.size(), 4u);
  EXPECT_NEAR(t.columns[0].numbers[2], 1700000000.05, 1e-6);

  TempDir tmp;
  const std::string path = tmp.File("tiny.mat");
  std::ofstream(path, std::ios::binary) << bytes;
  Drive d;
  st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 4u);
  EXPECT_NEAR(d.imu[1].t_s, 1700000000.025, 1e-6);
  EXPECT_NEAR(d.imu[3].gyro_rad_s.x(), 0.04, 1e-12);
  EXPECT_NEAR(d.imu[0].accel_m_s2.z(), -9.8, 1e-12);
  EXPECT_NEAR(d.imu[0].mag_gauss.z(), 0.4, 1e-12);
  EXPECT_TRUE(HasNote(d, "UTC-05:00"));

  // Cut short, the file is refused with a message naming it, never read past its end.
  for (size_t cut : {bytes.size() - 9, bytes.size() / 2, size_t{200}}) {
    std::vector<MatTable> none;
    Status bad = ParseMatTables(bytes.substr(0, cut), "cut.mat", MatTableOptions{}, &none);
    if (bad.ok()) {
      EXPECT_TRUE(none.empty() || none[0].columns.size() < 12u) << cut;
    } else {
      EXPECT_NE(bad.message().find("cut.mat"), std::string::npos) << bad.message();
    }
  }
}

}  // namespace
}  // namespace navfuse
