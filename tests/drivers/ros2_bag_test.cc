// ROS 2 bags: sqlite3 (.db3) and MCAP storage, on the real recordings (counts and decoded values)
// and on files built here (chunk compressions, the file's own schema, corrupt and truncated
// files).
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "drivers/drive_builder.h"
#include "drivers/readers.h"
#include "drivers/recording.h"
#include "drivers/ros_message.h"
#include "tests/drivers/cdr_test_util.h"
#include "tests/drivers/db3_test_util.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::CdrWriter;
using testing::Db3Writer;
using testing::McapWriter;
using testing::TempDir;
using testing::WithChecksum;

constexpr double kDeg = M_PI / 180.0;
const char kShriragBag[] = "nu-f24-shrirag10/data_going_in_circles.bag";
const char kShriragDb3[] =
    "nu-f24-shrirag10/data_going_in_circles.bag/data_going_in_circles.bag_0.db3";
const char kRhoqueBag[] = "nu-f25-rhoque-circles/going_in_circles1";
const char kRhoqueMcap[] = "nu-f25-rhoque-circles/going_in_circles1/going_in_circles1_0.mcap";

struct ReadResult {
  Status status;
  Drive drive;
};

ReadResult ReadWith(Status (*reader)(const std::string&, const ReadOptions&, DriveBuilder*),
                    const std::string& path) {
  ReadResult r;
  DriveBuilder b(&r.drive);
  r.status = reader(path, ReadOptions{}, &b);
  b.Finish();
  return r;
}

void WriteFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
}

bool AnyRejectContains(const Drive& d, const std::string& text) {
  for (const RejectedLine& r : d.rejects) {
    if (r.reason.find(text) != std::string::npos) return true;
  }
  return false;
}

bool AnyNoteContains(const Drive& d, const std::string& text) {
  for (const std::string& n : d.notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

// ---------------------------------------------------------------- real recordings

TEST(Ros2Sqlite, ShriragCirclesCounts) {
  NAVFUSE_REQUIRE_DATASET(kShriragDb3);
  ReadResult r = ReadWith(ReadRos2Sqlite, testing::SharedDataset(kShriragDb3));
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 5102u);
  // 460 GPS messages, each fix repeated about 3.6 times: 128 distinct header stamps.
  EXPECT_EQ(r.drive.gps.size(), 128u);
  EXPECT_EQ(r.drive.duplicates_dropped, 332u);
  EXPECT_TRUE(r.drive.rejects.empty()) << r.drive.rejects.front().reason;
  ASSERT_FALSE(r.drive.imu.empty());
  // First /imu message: raw "$VNYMR,-030.728,-005.885,+000.311,+00.1384,+00.1897,+00.4374,
  // -00.375,+00.285,-10.472,+00.050567,+00.010005,+00.001855*6C", header stamp 1729636347.57.
  const ImuSample& s = r.drive.imu.front();
  EXPECT_NEAR(s.t_s, 1729636347.571, 0.001);
  EXPECT_NEAR(s.yaw_rad, -30.728 * kDeg, 1e-9);
  EXPECT_NEAR(s.mag_gauss.x(), 0.1384, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.z(), -10.472, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s.x(), 0.050567, 1e-9);
  const GpsFix& g = r.drive.gps.front();
  EXPECT_NEAR(g.lat_deg, 42.33694667, 1e-7);
  EXPECT_NEAR(g.lon_deg, -71.08959167, 1e-7);
  EXPECT_NEAR(g.alt_m, 18.6, 1e-6);
}

TEST(Ros2Sqlite, ShriragCirclesThroughReadRecordings) {
  NAVFUSE_REQUIRE_DATASET(kShriragBag);
  Drive drive;
  Status st = ReadRecordings({testing::SharedDataset(kShriragBag)}, ReadOptions{}, &drive);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(drive.imu.size(), 5102u);
  EXPECT_EQ(drive.gps.size(), 128u);
}

// circles.mat is the author's export of the same run: sample for sample the same numbers
// (the .mat holds mag in tesla, the bag's raw sentence gauss).
TEST(Ros2Sqlite, ShriragDb3AgreesWithItsMatExport) {
  NAVFUSE_REQUIRE_DATASET(kShriragBag);
  NAVFUSE_REQUIRE_DATASET("nu-f24-shrirag10/circles.mat");
  Drive bag, mat;
  Status st = ReadRecordings({testing::SharedDataset(kShriragBag)}, ReadOptions{}, &bag);
  ASSERT_TRUE(st.ok()) << st.message();
  st =
      ReadRecordings({testing::SharedDataset("nu-f24-shrirag10/circles.mat")}, ReadOptions{}, &mat);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(bag.imu.size(), mat.imu.size());
  ASSERT_EQ(bag.gps.size(), mat.gps.size());
  double worst_t = 0, worst_gyro = 0, worst_accel = 0, worst_mag = 0, worst_pos = 0;
  for (size_t i = 0; i < bag.imu.size(); ++i) {
    worst_t = std::max(worst_t, std::abs(bag.imu[i].t_s - mat.imu[i].t_s));
    worst_gyro = std::max(worst_gyro, (bag.imu[i].gyro_rad_s - mat.imu[i].gyro_rad_s).norm());
    worst_accel = std::max(worst_accel, (bag.imu[i].accel_m_s2 - mat.imu[i].accel_m_s2).norm());
    worst_mag = std::max(worst_mag, (bag.imu[i].mag_gauss - mat.imu[i].mag_gauss).norm());
  }
  for (size_t i = 0; i < bag.gps.size(); ++i) {
    worst_t = std::max(worst_t, std::abs(bag.gps[i].t_s - mat.gps[i].t_s));
    worst_pos = std::max(worst_pos, std::abs(bag.gps[i].lat_deg - mat.gps[i].lat_deg) +
                                        std::abs(bag.gps[i].lon_deg - mat.gps[i].lon_deg));
  }
  EXPECT_LT(worst_t, 1e-5);
  EXPECT_LT(worst_gyro, 1e-6);
  EXPECT_LT(worst_accel, 1e-6);
  EXPECT_LT(worst_mag, 1e-6);
  EXPECT_LT(worst_pos, 1e-7);
}

// The layout inferred for imu_msgs/IMUmsg must put the numbers where the raw sentence says they
// are, in every message: mag (tesla = gauss * 1e-4), accel and gyro fields against the
// $VNYMR text of the same message.
TEST(Ros2Sqlite, ShriragImuLayoutMatchesRawSentence) {
  NAVFUSE_REQUIRE_DATASET(kShriragDb3);
  MsgRegistry reg(RosDialect::kRos2);
  reg.AddKnownTypes();
  const MsgType* imu = reg.Find("imu_interfaces/IMUmsg");
  const MsgType* gps = reg.Find("gps_interfaces/GPSmsg");
  ASSERT_NE(imu, nullptr);
  ASSERT_NE(gps, nullptr);
  sqlite3* db = nullptr;
  const std::string uri = "file:" + testing::SharedDataset(kShriragDb3) + "?immutable=1";
  ASSERT_EQ(sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr),
            SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(db, "SELECT topic_id, data FROM messages ORDER BY id", -1, &s, nullptr),
      SQLITE_OK);
  size_t imu_checked = 0, gps_checked = 0;
  FlatMessage m;
  while (sqlite3_step(s) == SQLITE_ROW) {
    const bool is_imu = sqlite3_column_int(s, 0) == 1;
    const auto* data = static_cast<const uint8_t*>(sqlite3_column_blob(s, 1));
    const size_t size = static_cast<size_t>(sqlite3_column_bytes(s, 1));
    Status st = DecodeCdr(reg, is_imu ? *imu : *gps, data, size, &m);
    ASSERT_TRUE(st.ok()) << st.message();
    auto value = [&](const std::string& name) {
      for (size_t i = 0; i < m.names.size(); ++i) {
        if (m.names[i] == name) return m.values[i];
      }
      ADD_FAILURE() << "no field " << name;
      return FieldValue{};
    };
    if (is_imu) {
      ASSERT_EQ(m.names.size(), 3u + (3 + 4 + 9 + 3 + 9 + 3 + 9) + (3 + 3 + 9) + 1);
      const std::string raw = value("raw").text;
      const std::vector<std::string> f = SplitCommas(raw.substr(0, raw.find('*')));
      ASSERT_EQ(f.size(), 13u) << raw;
      EXPECT_NEAR(value("mag_field.magnetic_field.x").number, std::stod(f[4]) * 1e-4, 1e-12);
      EXPECT_NEAR(value("mag_field.magnetic_field.z").number, std::stod(f[6]) * 1e-4, 1e-12);
      EXPECT_NEAR(value("imu.linear_acceleration.y").number, std::stod(f[8]), 1e-9);
      EXPECT_NEAR(value("imu.angular_velocity.z").number, std::stod(f[12]), 1e-9);
      EXPECT_EQ(value("header.frame_id").text, "IMU1_Frame");
      ++imu_checked;
    } else {
      EXPECT_NEAR(value("latitude").number, 42.337, 0.01);
      EXPECT_NEAR(value("longitude").number, -71.09, 0.01);
      EXPECT_EQ(value("zone").number, 19);
      EXPECT_EQ(value("letter").text, "T");
      EXPECT_NEAR(value("utm_northing").number, 4.6887e6, 2e3);
      ++gps_checked;
    }
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  EXPECT_EQ(imu_checked, 5102u);
  EXPECT_EQ(gps_checked, 460u);
}

TEST(Mcap, RhoqueCirclesCounts) {
  NAVFUSE_REQUIRE_DATASET(kRhoqueMcap);
  ReadResult r = ReadWith(ReadMcap, testing::SharedDataset(kRhoqueMcap));
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 2983u);
  EXPECT_EQ(r.drive.gps.size(), 74u);
  EXPECT_TRUE(r.drive.rejects.empty()) << r.drive.rejects.front().reason;
  ASSERT_FALSE(r.drive.imu.empty());
  // "$VNYMR,-041.437,-007.302,+000.690,-00.1044,-00.1471,+00.4662,-01.305,-00.128,-10.355,
  // +00.000058,+00.000441,+00.000555*67"
  const ImuSample& s = r.drive.imu.front();
  EXPECT_NEAR(s.t_s, 1763553910.35, 0.01);
  EXPECT_NEAR(s.yaw_rad, -41.437 * kDeg, 1e-9);
  EXPECT_NEAR(s.mag_gauss.y(), -0.1471, 1e-9);
  EXPECT_NEAR(s.accel_m_s2.x(), -1.305, 1e-9);
  const GpsFix& g = r.drive.gps.front();
  EXPECT_NEAR(g.lat_deg, 42.39134667, 1e-7);
  EXPECT_NEAR(g.lon_deg, -71.13892333, 1e-7);
  EXPECT_NEAR(g.hdop, 1.25, 1e-9);  // only the $GPGGA text (gpgga_read) holds HDOP
  // 74.6 s of IMU at 40 Hz.
  EXPECT_NEAR(r.drive.imu.back().t_s - s.t_s, 74.6, 0.5);
}

TEST(Mcap, RhoqueCirclesThroughReadRecordings) {
  NAVFUSE_REQUIRE_DATASET(kRhoqueBag);
  Drive drive;
  Status st = ReadRecordings({testing::SharedDataset(kRhoqueBag)}, ReadOptions{}, &drive);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(drive.imu.size(), 2983u);
  EXPECT_EQ(drive.gps.size(), 74u);
}

// ---------------------------------------------------------------- files built here

const int64_t kT0Ns = 1763553910000000000;

std::string VnymrBody(int i) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "VNYMR,%+08.3f,-007.302,+000.690,-00.1044,-00.1471,+00.4662,-01.305,-00.128,"
                "-10.355,+00.000058,+00.000441,%+010.6f",
                -41.0 + 0.1 * i, 0.001 * i);
  return buf;
}

std::string GgaSentence(int i) {
  char buf[128];
  std::snprintf(buf, sizeof buf,
                "GPGGA,1205%02d.000,4223.4808,N,07108.3354,W,1,08,1.25,7.4,M,-33.7,M,,", 10 + i);
  return WithChecksum(buf);
}

std::vector<uint8_t> VectornavMessage(int i) {
  const int64_t t = kT0Ns + int64_t(i) * 25000000;
  CdrWriter w;
  w.Header(static_cast<int32_t>(t / 1000000000), static_cast<uint32_t>(t % 1000000000), "imu");
  w.Header(0, 0, "imu");  // imu.header
  for (int k = 0; k < 4 + 9 + 3 + 9 + 3 + 9; ++k) w.F64(0.0);
  w.Header(0, 0, "imu");  // mag_field.header
  for (int k = 0; k < 3 + 9; ++k) w.F64(0.0);
  w.Str(WithChecksum(VnymrBody(i)));
  return w.bytes();
}

std::vector<uint8_t> CustomgpsMessage(int i) {
  const int64_t t = kT0Ns + i * 1000000000LL + 130000000;
  CdrWriter w;
  w.Header(static_cast<int32_t>(t / 1000000000), static_cast<uint32_t>(t % 1000000000), "gps");
  w.F64(42.39134667).F64(-71.13892333).F64(7.4).F64(322000.0).F64(4695000.0);
  w.U8(19).Str("T").F64(1.25).Str(GgaSentence(i));
  return w.bytes();
}

std::string KnownDefinition(const std::string& name) {
  for (const KnownRosType& k : KnownRosTypes(RosDialect::kRos2)) {
    if (k.full_name == name) return k.definition;
  }
  ADD_FAILURE() << "no known type " << name;
  return {};
}

constexpr int kImuCount = 20;
constexpr int kGpsCount = 3;

// Schemas, channels and messages as records (what goes into a chunk or the data section).
std::vector<uint8_t> SampleRecords() {
  std::vector<uint8_t> r;
  auto add = [&r](const std::vector<uint8_t>& rec) { r.insert(r.end(), rec.begin(), rec.end()); };
  add(McapWriter::Schema(1, "custom_interfaces/msg/Vectornav",
                         KnownDefinition("custom_interfaces/Vectornav")));
  add(McapWriter::Schema(2, "custom_msg/msg/Customgps", KnownDefinition("custom_msg/Customgps")));
  add(McapWriter::Channel(1, 1, "/imu"));
  add(McapWriter::Channel(2, 2, "/gps"));
  int g = 0;
  for (int i = 0; i < kImuCount; ++i) {
    add(McapWriter::Message(1, i, kT0Ns + int64_t(i) * 25000000, VectornavMessage(i)));
    if (i % 6 == 5 && g < kGpsCount) {
      add(McapWriter::Message(2, g, kT0Ns + g * 1000000000LL, CustomgpsMessage(g)));
      ++g;
    }
  }
  return r;
}

std::vector<uint8_t> McapFile(const std::string& compression, bool chunked = true,
                              bool bad_crc = false) {
  const std::vector<uint8_t> records = SampleRecords();
  McapWriter w;
  if (!chunked) {
    w.Append(records);
    return w.Finish();
  }
  std::vector<uint8_t> stored;
  if (compression.empty()) {
    stored = records;
  } else if (compression == "lz4") {
    stored.resize(LZ4F_compressFrameBound(records.size(), nullptr));
    size_t n =
        LZ4F_compressFrame(stored.data(), stored.size(), records.data(), records.size(), nullptr);
    EXPECT_FALSE(LZ4F_isError(n));
    stored.resize(n);
  } else if (compression == "zstd") {
    stored.resize(ZSTD_compressBound(records.size()));
    size_t n = ZSTD_compress(stored.data(), stored.size(), records.data(), records.size(), 3);
    EXPECT_FALSE(ZSTD_isError(n));
    stored.resize(n);
  }
  uint32_t crc = testing::TestCrc32(records);
  if (bad_crc) crc ^= 1;
  w.Append(McapWriter::Chunk(records, compression, stored, crc));
  return w.Finish();
}

std::vector<std::string> LineTexts(const Drive& d) {
  std::vector<std::string> out;
  for (const LogLine& l : d.lines) out.push_back(std::to_string(l.t_ns) + " " + l.text);
  return out;
}

TEST(Mcap, CompressionsDecodeTheSame) {
  TempDir dir;
  std::vector<std::string> reference;
  for (const auto& [name, compression, chunked] :
       std::vector<std::tuple<std::string, std::string, bool>>{{"plain", "", false},
                                                               {"chunk", "", true},
                                                               {"lz4", "lz4", true},
                                                               {"zstd", "zstd", true}}) {
    SCOPED_TRACE(name);
    const std::string path = dir.File(name + ".mcap");
    WriteFile(path, McapFile(compression, chunked));
    ReadResult r = ReadWith(ReadMcap, path);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_EQ(r.drive.imu.size(), size_t(kImuCount));
    EXPECT_EQ(r.drive.gps.size(), size_t(kGpsCount));
    EXPECT_TRUE(r.drive.rejects.empty()) << r.drive.rejects.front().reason;
    ASSERT_FALSE(r.drive.imu.empty());
    EXPECT_NEAR(r.drive.imu[5].yaw_rad, -40.5 * kDeg, 1e-9);
    EXPECT_NEAR(r.drive.imu[5].t_s, kT0Ns * 1e-9 + 5 * 0.025, 1e-6);
    ASSERT_FALSE(r.drive.gps.empty());
    EXPECT_NEAR(r.drive.gps[0].hdop, 1.25, 1e-9);
    if (reference.empty()) {
      reference = LineTexts(r.drive);
    } else {
      EXPECT_EQ(LineTexts(r.drive), reference);
    }
  }
  EXPECT_EQ(reference.size(), size_t(kImuCount + kGpsCount));
}

// The file's schema wins over navfuse's known layout of the same type name.
TEST(Mcap, UsesTheFileSchema) {
  const std::string schema = "string raw\nfloat32[] extra\nstd_msgs/Header header\n";
  std::vector<uint8_t> records = McapWriter::Schema(7, "custom_interfaces/msg/Vectornav", schema);
  auto add = [&records](const std::vector<uint8_t>& rec) {
    records.insert(records.end(), rec.begin(), rec.end());
  };
  add(McapWriter::Channel(3, 7, "/imu"));
  for (int i = 0; i < 4; ++i) {
    CdrWriter w;
    w.Str(WithChecksum(VnymrBody(i))).U32(2).Put<float>(1.f).Put<float>(2.f);
    const int64_t t = kT0Ns + int64_t(i) * 25000000;
    w.Header(static_cast<int32_t>(t / 1000000000), static_cast<uint32_t>(t % 1000000000), "x");
    add(McapWriter::Message(3, i, t, w.bytes()));
  }
  McapWriter mw;
  mw.Append(records);
  TempDir dir;
  const std::string path = dir.File("schema.mcap");
  WriteFile(path, mw.Finish());
  ReadResult r = ReadWith(ReadMcap, path);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 4u);
  EXPECT_TRUE(r.drive.rejects.empty()) << r.drive.rejects.front().reason;
  ASSERT_EQ(r.drive.imu.size(), 4u);
  EXPECT_NEAR(r.drive.imu[3].yaw_rad, -40.7 * kDeg, 1e-9);
}

TEST(Mcap, TruncatedFileKeepsWhatWasRead) {
  const std::vector<uint8_t> full = McapFile("", /*chunked=*/false);
  TempDir dir;
  // Cut in the middle of the 11th /imu message record: records before it are kept.
  const std::vector<uint8_t> records = SampleRecords();
  size_t header_end = McapWriter().Finish().size() - (9 + 4) - (9 + 20) - 8;
  size_t cut = header_end;
  {
    size_t pos = 0, imu_seen = 0;
    while (pos < records.size()) {
      uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= uint64_t(records[pos + 1 + i]) << (8 * i);
      if (records[pos] == 0x05 && records[pos + 9] == 1 && ++imu_seen == 11) {
        cut = header_end + pos + 30;
        break;
      }
      pos += 9 + len;
    }
  }
  ASSERT_GT(cut, header_end);
  const std::string path = dir.File("cut.mcap");
  WriteFile(path, std::vector<uint8_t>(full.begin(), full.begin() + cut));
  ReadResult r = ReadWith(ReadMcap, path);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 10u);
  EXPECT_EQ(r.drive.gps.size(), 1u);
  EXPECT_TRUE(
      AnyRejectContains(r.drive, "truncated in the record at byte " + std::to_string(cut - 30)));

  // Cut points all over the file: never a crash, and an error only when nothing usable was
  // read.
  for (size_t n = 0; n < full.size(); n += full.size() / 97) {
    const std::string p = dir.File("cut_" + std::to_string(n) + ".mcap");
    WriteFile(p, std::vector<uint8_t>(full.begin(), full.begin() + n));
    ReadResult rr = ReadWith(ReadMcap, p);
    EXPECT_EQ(rr.status.ok(), !rr.drive.imu.empty() || !rr.drive.gps.empty()) << n;
    if (!rr.status.ok()) {
      EXPECT_NE(rr.status.message().find(p), std::string::npos);
    }
  }
}

TEST(Mcap, CorruptChunksAreRejected) {
  TempDir dir;
  {
    const std::string path = dir.File("crc.mcap");
    WriteFile(path, McapFile("zstd", true, /*bad_crc=*/true));
    ReadResult r = ReadWith(ReadMcap, path);
    EXPECT_FALSE(r.status.ok());
    EXPECT_TRUE(AnyRejectContains(r.drive, "CRC mismatch"));
  }
  for (const std::string compression : {"lz4", "zstd"}) {
    SCOPED_TRACE(compression);
    std::vector<uint8_t> bytes = McapFile(compression);
    // Flip bytes inside the compressed payload (well after the chunk's fixed fields).
    for (size_t i = 120; i < 200 && i < bytes.size(); i += 3) bytes[i] ^= 0x5A;
    const std::string path = dir.File("bad_" + compression + ".mcap");
    WriteFile(path, bytes);
    ReadResult r = ReadWith(ReadMcap, path);
    EXPECT_FALSE(r.status.ok());
    EXPECT_FALSE(r.drive.rejects.empty());
    EXPECT_TRUE(r.drive.imu.empty());
  }
}

// A chunk whose header claims 1.5 GB uncompressed over a few kB of zstd: the reader refuses it
// (its stream holds far less) without allocating the size the chunk's
// header claims (the reader used to
// allocate the stated size before decompressing).
TEST(Mcap, ChunkClaimingGigabytesCostsNoMemory) {
  const std::vector<uint8_t> records = SampleRecords();
  std::vector<uint8_t> stored(ZSTD_compressBound(records.size()));
  stored.resize(ZSTD_compress(stored.data(), stored.size(), records.data(), records.size(), 3));
  std::vector<uint8_t> chunk =
      McapWriter::Chunk(records, "zstd", stored, testing::TestCrc32(records));
  const uint64_t claimed = uint64_t{1500} << 20;
  for (int i = 0; i < 8; ++i) chunk[1 + 8 + 16 + i] = static_cast<uint8_t>(claimed >> (8 * i));
  McapWriter w;
  w.Append(chunk);
  TempDir dir;
  const std::string path = dir.File("claims.mcap");
  WriteFile(path, w.Finish());
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  ReadResult r = ReadWith(ReadMcap, path);
  getrusage(RUSAGE_SELF, &after);
  EXPECT_TRUE(r.drive.imu.empty());
  EXPECT_TRUE(AnyRejectContains(r.drive, "instead of " + std::to_string(claimed)));
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 64 * 1024);  // kB: < 64 MB more at the peak
}

TEST(Mcap, NotAnMcapFile) {
  TempDir dir;
  const std::string path = dir.File("garbage.mcap");
  WriteFile(path, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', 0, 1, 2, 3});
  ReadResult r = ReadWith(ReadMcap, path);
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find("not an MCAP file"), std::string::npos);
  EXPECT_NE(r.status.message().find(path), std::string::npos);
  EXPECT_FALSE(ReadWith(ReadMcap, dir.File("absent.mcap")).status.ok());
}

TEST(Mcap, UnknownEncodingsAreNotedAndSkipped) {
  std::vector<uint8_t> records;
  auto add = [&records](const std::vector<uint8_t>& rec) {
    records.insert(records.end(), rec.begin(), rec.end());
  };
  {
    std::vector<uint8_t> c;
    McapWriter::U16(&c, 1);
    McapWriter::Str(&c, "my_pkg/msg/Thing");
    McapWriter::Str(&c, "jsonschema");
    McapWriter::Str(&c, "{}");
    McapWriter::Record(&records, 0x03, c);
  }
  add(McapWriter::Channel(1, 1, "/thing"));
  add(McapWriter::Message(1, 0, kT0Ns, {0, 1, 0, 0, 1, 2, 3, 4}));
  McapWriter w;
  w.Append(records);
  TempDir dir;
  const std::string path = dir.File("thing.mcap");
  WriteFile(path, w.Finish());
  ReadResult r = ReadWith(ReadMcap, path);
  EXPECT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find("/thing"), std::string::npos) << r.status.message();
  EXPECT_TRUE(AnyNoteContains(r.drive, "jsonschema")) << ::testing::PrintToString(r.drive.notes);
}

// ---------------------------------------------------------------- db3 built here

std::vector<uint8_t> ImuMsgMessage(int i) { return VectornavMessage(i); }  // same layout

std::vector<uint8_t> NavSatFixMessage(int i) {
  const int64_t t = kT0Ns + i * 1000000000LL;
  CdrWriter w;
  w.Header(static_cast<int32_t>(t / 1000000000), static_cast<uint32_t>(t % 1000000000), "gps");
  w.Put<int8_t>(0).Put<uint16_t>(1);  // status: STATUS_FIX, SERVICE_GPS
  w.F64(42.3913 + 1e-5 * i).F64(-71.1389).F64(7.4);
  for (int k = 0; k < 9; ++k) w.F64(0.0);
  w.U8(0);
  return w.bytes();
}

TEST(Ros2Sqlite, SyntheticBagWithKnownUnknownAndCorruptTopics) {
  TempDir dir;
  const std::string path = dir.File("bag_0.db3");
  {
    Db3Writer w(path);
    w.Topic(1, "/imu", "imu_msgs/msg/IMUmsg");
    w.Topic(2, "/fix", "sensor_msgs/msg/NavSatFix");
    w.Topic(3, "/odd", "unknown_pkg/msg/Thing");
    w.Topic(4, "/json", "std_msgs/msg/String", "json");
    for (int i = 0; i < 12; ++i) {
      w.Message(1, kT0Ns + int64_t(i) * 25000000, ImuMsgMessage(i));
      if (i % 4 == 0) w.Message(2, kT0Ns + int64_t(i) * 250000000, NavSatFixMessage(i / 4));
      w.Message(3, kT0Ns, {0, 1, 0, 0});
    }
    std::vector<uint8_t> cut = ImuMsgMessage(12);
    cut.resize(cut.size() / 2);
    w.Message(1, kT0Ns + 12 * 25000000, cut);  // message row 28
  }
  ReadResult r = ReadWith(ReadRos2Sqlite, path);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 12u);
  EXPECT_EQ(r.drive.gps.size(), 3u);
  ASSERT_EQ(r.drive.rejects.size(), 1u);
  EXPECT_EQ(r.drive.rejects[0].source, path + " /imu");
  EXPECT_EQ(r.drive.rejects[0].line, 28);
  EXPECT_NE(r.drive.rejects[0].reason.find("CDR"), std::string::npos);
  EXPECT_TRUE(AnyNoteContains(r.drive, "/odd")) << ::testing::PrintToString(r.drive.notes);
  EXPECT_TRUE(AnyNoteContains(r.drive, "/json"));
  ASSERT_EQ(r.drive.gps.size(), 3u);
  EXPECT_NEAR(r.drive.gps[2].lat_deg, 42.3913 + 2e-5, 1e-7);
  EXPECT_NEAR(r.drive.imu[11].yaw_rad, -39.9 * kDeg, 1e-9);
}

// metadata.yaml names the type when the topics table's name is not one we know.
TEST(Ros2Sqlite, TypeFromMetadataYaml) {
  TempDir dir;
  const std::string path = dir.File("bag_0.db3");
  {
    Db3Writer w(path);
    w.Topic(1, "/imu", "renamed_pkg/msg/Whatever");
    for (int i = 0; i < 3; ++i) w.Message(1, kT0Ns + int64_t(i) * 25000000, ImuMsgMessage(i));
  }
  // Without it the type has no definition: only the raw sentences are read.
  EXPECT_TRUE(AnyNoteContains(ReadWith(ReadRos2Sqlite, path).drive, "has no definition"));
  {
    std::ofstream y(dir.File("metadata.yaml"));
    y << "rosbag2_bagfile_information:\n  topics_with_message_count:\n"
         "    - topic_metadata:\n        name: /imu\n        type: imu_msgs/msg/IMUmsg\n"
         "        serialization_format: cdr\n      message_count: 3\n";
  }
  ReadResult r = ReadWith(ReadRos2Sqlite, path);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 3u);
  EXPECT_FALSE(AnyNoteContains(r.drive, "has no definition"));
}

TEST(Ros2Sqlite, UnusableFilesAreErrorsNamingTheFile) {
  TempDir dir;
  {
    const std::string path = dir.File("only_unknown.db3");
    {
      Db3Writer w(path);
      w.Topic(1, "/odd", "unknown_pkg/msg/Thing");
      w.Message(1, kT0Ns, {0, 1, 0, 0});
    }
    ReadResult r = ReadWith(ReadRos2Sqlite, path);
    ASSERT_FALSE(r.status.ok());
    EXPECT_NE(r.status.message().find(path), std::string::npos);
    EXPECT_NE(r.status.message().find("unknown_pkg/msg/Thing"), std::string::npos)
        << r.status.message();
  }
  {
    const std::string path = dir.File("text.db3");
    std::ofstream(path) << "this is not a database\n";
    ReadResult r = ReadWith(ReadRos2Sqlite, path);
    ASSERT_FALSE(r.status.ok());
    EXPECT_NE(r.status.message().find(path), std::string::npos);
  }
  {
    // An SQLite database that is not a bag.
    const std::string path = dir.File("other.db3");
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t(x INTEGER); INSERT INTO t VALUES(1);", nullptr, nullptr,
                 nullptr);
    sqlite3_close(db);
    ReadResult r = ReadWith(ReadRos2Sqlite, path);
    ASSERT_FALSE(r.status.ok());
    EXPECT_NE(r.status.message().find("not a ROS 2"), std::string::npos) << r.status.message();
  }
  EXPECT_FALSE(ReadWith(ReadRos2Sqlite, dir.File("absent.db3")).status.ok());
}

// A damaged database: whatever sqlite can still read is used, the rest is a reject or an
// error naming the file, never a crash.
TEST(Ros2Sqlite, TruncatedAndDamagedDatabases) {
  TempDir dir;
  const std::string good = dir.File("good.db3");
  {
    Db3Writer w(good);
    w.Topic(1, "/imu", "imu_msgs/msg/IMUmsg");
    w.Exec("BEGIN");
    for (int i = 0; i < 400; ++i)
      w.Message(1, kT0Ns + int64_t(i) * 25000000, ImuMsgMessage(i % 50));
    w.Exec("COMMIT");
  }
  const std::vector<uint8_t> bytes = ReadBytes(good);
  ASSERT_GT(bytes.size(), 8192u);
  for (size_t keep : {bytes.size() / 2, bytes.size() - 1000, size_t(4096), size_t(100)}) {
    SCOPED_TRACE(keep);
    const std::string path = dir.File("cut_" + std::to_string(keep) + ".db3");
    WriteFile(path, std::vector<uint8_t>(bytes.begin(), bytes.begin() + keep));
    ReadResult r = ReadWith(ReadRos2Sqlite, path);
    if (r.status.ok()) {
      EXPECT_FALSE(r.drive.rejects.empty());
      EXPECT_LT(r.drive.imu.size(), 400u);
    } else {
      EXPECT_NE(r.status.message().find(path), std::string::npos);
    }
  }
  {
    std::vector<uint8_t> damaged = bytes;
    for (size_t i = damaged.size() / 3; i < damaged.size() / 3 + 3000; ++i) damaged[i] = 0xA5;
    const std::string path = dir.File("damaged.db3");
    WriteFile(path, damaged);
    ReadResult r = ReadWith(ReadRos2Sqlite, path);
    if (r.status.ok()) {
      EXPECT_LT(r.drive.imu.size(), 400u);
      EXPECT_FALSE(r.drive.rejects.empty());
    }
  }
}

}  // namespace
}  // namespace navfuse
