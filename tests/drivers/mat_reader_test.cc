// MATLAB .mat files: structs of arrays (shrirag10), bare matrices with a lost longitude sign
// (makiseyuki), MATLAB tables (rahulkumar, read), and hand-written files made with matio.
#include <gtest/gtest.h>
#include <matio.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "drivers/readers.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;
using testing::TempDir;

constexpr double kDeg = M_PI / 180.0;

bool HasNote(const Drive& d, const std::string& part) {
  for (const auto& n : d.notes) {
    if (n.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(MatReader, StructsOfArraysCircles) {
  const std::string rel = "nu-f24-shrirag10/circles.mat";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 5102u);
  // 460 rows, each fix repeated about 3.6 times: 128 unique fixes.
  EXPECT_EQ(d.gps.size(), 128u);
  EXPECT_EQ(d.duplicates_dropped, 460u - 128u);
  EXPECT_EQ(d.rejects.size(), 0u);
  // imu.magnetometer_x(1) = 1.384e-05 T; angular_velocity_x(1) = 0.050567.
  const ImuSample& s = d.imu.front();
  EXPECT_NEAR(s.mag_gauss.x(), 0.1384, 1e-9);
  EXPECT_NEAR(s.mag_gauss.z(), 0.4374, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s.x(), 0.050567, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.z(), -10.472, 1e-9);
  EXPECT_TRUE(s.has_attitude());  // from the orientation quaternion
  EXPECT_NE(d.mag_units_found.find("tesla"), std::string::npos) << d.mag_units_found;
  EXPECT_NEAR(d.gps.front().lat_deg, 42.33694667, 1e-7);
  EXPECT_NEAR(d.gps.front().lon_deg, -71.08959167, 1e-7);
  EXPECT_NEAR(d.gps.front().alt_m, 18.6, 1e-6);
}

TEST(MatReader, StructsOfArraysDrive) {
  const std::string rel = "nu-f24-shrirag10/drive.mat";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 36427u);
  EXPECT_EQ(d.gps.size(), 911u);
  // Correctly signed: the GPS track turns with the gyro.
  HandednessResult h = GpsHandedness(d);
  EXPECT_TRUE(h.decided);
  EXPECT_FALSE(h.mirrored);
  EXPECT_GT(h.correlation, 0.6);
}

TEST(MatReader, BareImuMatrixByShape) {
  const std::string rel = "nu-s19-makiseyuki/testdrive_imu.mat";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.imu.size(), 50797u);
  // data(1,:) = 1551320675.348 172.034 -1.653 0.043 -0.2129 0.0261 0.4799 -0.307 -0.862 -10.261
  //             -0.005531 0.003761 -0.206463
  const ImuSample& s = d.imu.front();
  EXPECT_NEAR(s.t_s, 1551320675.348, 1e-3);
  EXPECT_NEAR(s.yaw_rad, 172.034 * kDeg, 1e-9);
  EXPECT_NEAR(s.roll_rad, 0.043 * kDeg, 1e-9);
  EXPECT_NEAR(s.mag_gauss.x(), -0.2129, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.z(), -10.261, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s.z(), -0.206463, 1e-9);
  EXPECT_NE(d.mag_units_found.find("gauss"), std::string::npos);
}

TEST(MatReader, BareGpsMatrixAloneKeepsSignAndSaysSo) {
  const std::string rel = "nu-s19-makiseyuki/testdrive_gps.mat";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  CheckGpsHandedness(&d);  // nothing to compare with: stays unverified
  EXPECT_EQ(d.gps.size(), 1270u);
  // Column 1 is Unix microseconds: 1.551320676068872e15.
  EXPECT_NEAR(d.gps.front().t_s, 1551320676.068872, 1e-5);
  EXPECT_NEAR(d.gps.front().lat_deg, 42.33704233, 1e-7);
  EXPECT_NEAR(d.gps.front().lon_deg, 71.08978817, 1e-7);
  EXPECT_TRUE(HasNote(d, std::string(kLongitudeSignUnverified)));
}

TEST(MatReader, LostLongitudeSignFlippedByGyroEvidence) {
  const std::string imu = "nu-s19-makiseyuki/testdrive_imu.mat";
  const std::string gps = "nu-s19-makiseyuki/testdrive_gps.mat";
  NAVFUSE_REQUIRE_DATASET(imu);
  NAVFUSE_REQUIRE_DATASET(gps);
  Drive d;
  Status st = ReadRecordings({SharedDataset(gps), SharedDataset(imu)}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  HandednessResult before = GpsHandedness(d);
  CheckGpsHandedness(&d);  // a no-op if DriveBuilder::Finish has run it already
  ASSERT_EQ(d.gps.size(), 1270u);
  for (const GpsFix& f : d.gps) ASSERT_LT(f.lon_deg, 0);
  EXPECT_NEAR(d.gps.front().lon_deg, -71.08978817, 1e-7);
  EXPECT_TRUE(HasNote(d, "longitude sign flipped to west on 1270 fixes"));
  EXPECT_FALSE(HasNote(d, std::string(kLongitudeSignUnverified)));
  // Before the flip (unless Finish already flipped): the mirror image.
  if (before.mirrored) {
    EXPECT_LT(before.correlation, -0.7);
  }
  // After it: the track turns with the gyro.
  HandednessResult after = GpsHandedness(d);
  EXPECT_TRUE(after.decided);
  EXPECT_GT(after.correlation, 0.7);
  // The re-encoded GGA lines say W, with valid checksums.
  size_t gga = 0;
  for (const LogLine& l : d.lines) {
    if (l.stream != Stream::kGps) continue;
    ++gga;
    SentenceResult r = ParseSentence(l.text);
    ASSERT_TRUE(r) << r.error << ": " << l.text;
    ASSERT_LT(std::get<GgaSentence>(*r.sentence).lon_deg, 0) << l.text;
  }
  EXPECT_EQ(gga, 1270u);
  // Checking again changes nothing.
  CheckGpsHandedness(&d);
  EXPECT_LT(d.gps.front().lon_deg, 0);
}

// Tables are read since drivers/mat_table (counts and ranges: tests/drivers/mat_table_test.cc).
TEST(MatReader, MatlabTablesAreRead) {
  for (const char* rel : {"nu-f22-rahulkumar/imucircle1.mat", "nu-f22-rahulkumar/imudriving1.mat",
                          "nu-f22-rahulkumar/gpsdriving1.mat"}) {
    if (!std::filesystem::exists(SharedDataset(rel))) GTEST_SKIP() << rel << " absent";
    Drive d;
    Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
    ASSERT_TRUE(st.ok()) << rel << ": " << st.message();
    EXPECT_TRUE(HasNote(d, "MATLAB table of")) << rel;
  }
}

TEST(MatReader, NothingRecognisableNamesTheVariables) {
  const std::string rel = "nu-f22-rahulkumar/author_results/vel_forward.mat";
  NAVFUSE_REQUIRE_DATASET(rel);
  Drive d;
  Status st = ReadRecordings({SharedDataset(rel)}, ReadOptions{}, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(SharedDataset(rel)), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("corr_vel (numeric 17282x1)"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("gps_vel"), std::string::npos) << st.message();
}

// --- hand-made files ---

matvar_t* Vector(const char* name, const std::vector<double>& v, bool row = true) {
  size_t dims[2] = {row ? 1 : v.size(), row ? v.size() : 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(v.data()), 0);
}

// A rows x cols double matrix (column-major data) written to m.
void WriteMatrix(mat_t* m, const char* name, size_t rows, size_t cols, std::vector<double> data,
                 matio_compression compression) {
  size_t dims[2] = {rows, cols};
  matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(Mat_VarWrite(m, v, compression), 0);
  Mat_VarFree(v);
}

TEST(MatReader, HandMadeStructWithCellOfSentencesAndMatrixColumns) {
  TempDir tmp;
  const std::string path = tmp.File("vn.mat");
  const std::vector<std::string> raw = {
      "$VNYMR,-041.462,-007.306,+000.696,-00.1057,-00.1457,+00.4661,-01.332,-00.125,-10.367,"
      "-00.000398,-00.003449,-00.000442*6D",
      "$VNYMR,-041.463,-007.307,+000.697,-00.1031,-00.1498,+00.4678,-01.309,-00.105,-10.389,"
      "-00.000363,+00.000453,-00.000419*69",
      "$VNYMR,-041.463,-007.307,+000.697,-00.1031,-00.1498,+00.4678,-01.309,-00.105,-10.389,"
      "-00.000363,+00.000453,-00.000419*00",  // bad checksum: a reject
  };
  {
    mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(m, nullptr);
    const char* fields[] = {"time", "raw", "cov"};
    size_t one[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct("vn", 2, one, fields, 3);
    std::vector<double> t = {1763553909.398, 1763553909.424, 1763553909.450};
    Mat_VarSetStructFieldByName(s, "time", 0, Vector("time", t, false));
    size_t cdims[2] = {3, 1};
    matvar_t** cells = new matvar_t*[3];
    for (int i = 0; i < 3; ++i) {
      size_t sd[2] = {1, raw[i].size()};
      cells[i] = Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF8, 2, sd,
                               const_cast<char*>(raw[i].data()), 0);
    }
    // The cell copies the pointer array and owns the elements.
    Mat_VarSetStructFieldByName(s, "raw", 0,
                                Mat_VarCreate("raw", MAT_C_CELL, MAT_T_CELL, 2, cdims, cells, 0));
    delete[] cells;
    std::vector<double> cov(27, 0.0);
    size_t covd[2] = {3, 9};
    Mat_VarSetStructFieldByName(
        s, "cov", 0, Mat_VarCreate("cov", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, covd, cov.data(), 0));
    ASSERT_EQ(Mat_VarWrite(m, s, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(s);
    Mat_Close(m);
  }
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 2u);
  EXPECT_FALSE(d.reencoded);
  EXPECT_EQ(d.lines.front().text, raw[0]);
  EXPECT_NEAR(d.imu.front().t_s, 1763553909.398, 1e-6);
  ASSERT_EQ(d.rejects.size(), 1u);
  EXPECT_EQ(d.rejects[0].source, path + " vn");
  EXPECT_EQ(d.rejects[0].line, 3);
}

TEST(MatReader, HandMadeTransposedGpsMatrixAndUnknownVariable) {
  TempDir tmp;
  const std::string path = tmp.File("gps.mat");
  {
    mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(m, nullptr);
    // 4 x N (time in ms, lat, lon, alt): rows are fields.
    const size_t n = 5;
    std::vector<double> a(4 * n);
    for (size_t i = 0; i < n; ++i) {
      a[0 + 4 * i] = 1711303183000.0 + 1000.0 * i;
      a[1 + 4 * i] = 42.3371 + 1e-5 * i;
      a[2 + 4 * i] = -71.0894;
      a[3 + 4 * i] = 10.0 + i;
    }
    WriteMatrix(m, "fixes", 4, n, a, MAT_COMPRESSION_ZLIB);
    WriteMatrix(m, "junk", 3, 3, std::vector<double>(9, 1.0), MAT_COMPRESSION_NONE);
    Mat_Close(m);
  }
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.gps.size(), 5u);
  EXPECT_NEAR(d.gps[2].t_s, 1711303185.0, 1e-6);
  EXPECT_NEAR(d.gps[2].lat_deg, 42.33712, 1e-9);
  EXPECT_NEAR(d.gps[2].lon_deg, -71.0894, 1e-9);
  EXPECT_NEAR(d.gps[2].alt_m, 12.0, 1e-6);
  // Negative longitudes need no check.
  EXPECT_FALSE(HasNote(d, std::string(kLongitudeSignUnverified)));

  // Only the unknown variable: an error listing it.
  const std::string path2 = tmp.File("junk.mat");
  {
    mat_t* m = Mat_CreateVer(path2.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(m, nullptr);
    WriteMatrix(m, "junk", 3, 3, std::vector<double>(9, 1.0), MAT_COMPRESSION_NONE);
    Mat_Close(m);
  }
  Drive d2;
  st = ReadRecordings({path2}, ReadOptions{}, &d2);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(path2), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("junk (numeric 3x3)"), std::string::npos) << st.message();
}

TEST(MatReader, GarbageAfterMatHeaderIsAnError) {
  TempDir tmp;
  const std::string path = tmp.File("bad.mat");
  std::string bytes = "MATLAB 5.0 MAT-file, Platform: x";
  bytes.resize(116, ' ');
  bytes += std::string(8, '\0');
  bytes += std::string("\x00\x01IM", 4);
  for (int i = 0; i < 2000; ++i) bytes.push_back(static_cast<char>((i * 131 + 7) % 256));
  std::ofstream(path, std::ios::binary) << bytes;
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(path), std::string::npos) << st.message();
}

// The byte offsets of the top-level data elements of a MAT v5 file.
std::vector<size_t> TopLevelElements(const std::string& bytes) {
  std::vector<size_t> at;
  for (size_t pos = 128; pos + 8 <= bytes.size();) {
    at.push_back(pos);
    uint32_t type, n;
    std::memcpy(&type, bytes.data() + pos, 4);
    std::memcpy(&n, bytes.data() + pos + 4, 4);
    pos += 8 + (type == 15 ? n : (n + 7) / 8 * 8);
  }
  return at;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A GPS matrix (time in ms, lat, lon, alt per row) followed by a second variable, uncompressed.
void WriteGpsThenMore(const std::string& path, mat_ft version) {
  mat_t* m = Mat_CreateVer(path.c_str(), nullptr, version);
  ASSERT_NE(m, nullptr);
  const size_t n = 5;
  std::vector<double> a(4 * n);
  for (size_t i = 0; i < n; ++i) {
    a[i] = 1711303183000.0 + 1000.0 * i;
    a[i + n] = 42.3371 + 1e-5 * i;
    a[i + 2 * n] = -71.0894;
    a[i + 3 * n] = 10.0;
  }
  WriteMatrix(m, "fixes", n, 4, a, MAT_COMPRESSION_NONE);
  WriteMatrix(m, "more", 2, 3, std::vector<double>(6, 1.0), MAT_COMPRESSION_NONE);
  Mat_Close(m);
}

void WriteInt32(std::string* bytes, size_t at, int32_t v) { std::memcpy(&(*bytes)[at], &v, 4); }

// libmatio allocates what an array's dimensions claim before reading it: a damaged
// header once
// asked for 5.6 GB. Such a variable is refused before matio sees it; the ones before it are read
// and a note says where the file is damaged.
TEST(MatReader, ArrayClaimingMoreThanItsBytesIsRefusedAndEarlierVariablesKept) {
  TempDir tmp;
  const std::string path = tmp.File("claims.mat");
  WriteGpsThenMore(path, MAT_FT_MAT5);
  std::string bytes = ReadBytes(path);
  const std::vector<size_t> at = TopLevelElements(bytes);
  ASSERT_EQ(at.size(), 2u);
  // miMATRIX tag (8), array flags (16), dimensions tag (8), then the two dimensions.
  WriteInt32(&bytes, at[1] + 32, 40000);
  WriteInt32(&bytes, at[1] + 36, 40000);  // 1.6e9 doubles claimed, 6 stored
  const std::string damaged = tmp.File("damaged.mat");
  std::ofstream(damaged, std::ios::binary) << bytes;
  Drive d;
  Status st = ReadRecordings({damaged}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 5u);
  EXPECT_TRUE(HasNote(d, damaged + ": damaged from byte " + std::to_string(at[1])));
  EXPECT_TRUE(HasNote(d, "variable 'more'"));
  EXPECT_TRUE(HasNote(d, "fewer values than elements"));

  // The same claim in the first variable: nothing sound to read, an error naming the file.
  bytes = ReadBytes(path);
  WriteInt32(&bytes, at[0] + 32, 1 << 30);
  std::ofstream(damaged, std::ios::binary) << bytes;
  Drive d2;
  st = ReadRecordings({damaged}, ReadOptions{}, &d2);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(damaged + ": damaged MAT v5 file: data element 1 at byte 128 "
                                        "(variable 'fixes')"),
            std::string::npos)
      << st.message();
}

// The same inside a compressed variable, and a cell claiming more entries than it holds.
TEST(MatReader, CompressedVariableClaimingTooMuchIsRefused) {
  TempDir tmp;
  const std::string path = tmp.File("z.mat");
  {
    mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(m, nullptr);
    size_t cd[2] = {1, 2};
    matvar_t* cells[2];
    for (int i = 0; i < 2; ++i) {
      std::vector<double> one = {1.0 + i};
      size_t od[2] = {1, 1};
      cells[i] = Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, od, one.data(), 0);
    }
    matvar_t* c = Mat_VarCreate("c", MAT_C_CELL, MAT_T_CELL, 2, cd, cells, 0);
    ASSERT_EQ(Mat_VarWrite(m, c, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(c);
    Mat_Close(m);
  }
  std::string bytes = ReadBytes(path);
  ASSERT_EQ(TopLevelElements(bytes).size(), 1u);
  // Inflate, claim 2^20 x 2^10 cells, deflate again.
  uint32_t n;
  std::memcpy(&n, bytes.data() + 132, 4);
  std::string inflated(1 << 16, '\0');
  uLongf len = inflated.size();
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(&inflated[0]), &len,
                       reinterpret_cast<const Bytef*>(bytes.data() + 136), n),
            Z_OK);
  inflated.resize(len);
  WriteInt32(&inflated, 32, 1 << 20);
  WriteInt32(&inflated, 36, 1 << 10);
  std::string deflated(compressBound(inflated.size()), '\0');
  uLongf dlen = deflated.size();
  ASSERT_EQ(compress(reinterpret_cast<Bytef*>(&deflated[0]), &dlen,
                     reinterpret_cast<const Bytef*>(inflated.data()), inflated.size()),
            Z_OK);
  deflated.resize(dlen);
  std::string out = bytes.substr(0, 128);
  out += std::string("\x0f\0\0\0", 4);
  std::string size(4, '\0');
  WriteInt32(&size, 0, static_cast<int32_t>(dlen));
  out += size + deflated;
  std::ofstream(path, std::ios::binary) << out;
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("(variable 'c')"), std::string::npos) << st.message();
}

// Without a file header, MAT v4 files go through libmatio too, and are checked the same way.
TEST(MatReader, MatV4FileIsReadAndAVariableClaimingTooMuchIsRefused) {
  TempDir tmp;
  const std::string path = tmp.File("v4.mat");
  WriteGpsThenMore(path, MAT_FT_MAT4);
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 5u);
  EXPECT_FALSE(HasNote(d, "damaged"));

  // The first variable: 20-byte header, name "fixes\0", 5 x 4 doubles; then the second's rows.
  std::string bytes = ReadBytes(path);
  const size_t second = 20 + 6 + 5 * 4 * 8;
  ASSERT_GT(bytes.size(), second + 20);
  WriteInt32(&bytes, second + 4, 1 << 28);
  std::ofstream(path, std::ios::binary) << bytes;
  Drive d2;
  st = ReadRecordings({path}, ReadOptions{}, &d2);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d2.gps.size(), 5u);
  EXPECT_TRUE(HasNote(d2, "MAT v4 variable 2 at byte " + std::to_string(second) +
                              ": claims more bytes than the file holds"));
}

// v7.3 files are HDF5 underneath: matio reads them through HDF5, without the v5 check.
TEST(MatReader, MatV73FileIsRead) {
  TempDir tmp;
  const std::string path = tmp.File("v73.mat");
  WriteGpsThenMore(path, MAT_FT_MAT73);
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(d.gps.size(), 5u);
  EXPECT_NEAR(d.gps[2].lat_deg, 42.33712, 1e-9);
}

TEST(MatReader, EmptyOrTextFileNamedMatIsAnErrorNamingIt) {
  TempDir tmp;
  for (const std::string& text : {std::string(), std::string("time,lat,lon\n1,2,3\n")}) {
    const std::string path = tmp.File("odd.mat");
    std::ofstream(path, std::ios::binary) << text;
    Drive d;
    Status st = ReadRecordings({path}, ReadOptions{}, &d);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find(path + ": not a readable MATLAB .mat file ("), std::string::npos)
        << st.message();
  }
}

TEST(MatReader, BigEndianFileIsRefusedWithAReason) {
  TempDir tmp;
  const std::string path = tmp.File("be.mat");
  WriteGpsThenMore(path, MAT_FT_MAT5);
  std::string bytes = ReadBytes(path);
  bytes[126] = 'M';
  bytes[127] = 'I';
  std::ofstream(path, std::ios::binary) << bytes;
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find(path + ": a big-endian MAT file"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace navfuse
