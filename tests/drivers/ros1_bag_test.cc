// ROS 1 bag reader: real recordings (counts and values against their CSV exports) and bags
// written here (compressed chunks, connections only in the index, every kind of damage).
#include <bzlib.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lz4frame.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/drive_builder.h"
#include "drivers/readers.h"
#include "drivers/recording.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------------
// A small bag writer, after the layout rosbag itself writes.

void PutU32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }
void PutU64(std::string* s, uint64_t v) { s->append(reinterpret_cast<const char*>(&v), 8); }
std::string U32(uint32_t v) {
  std::string s;
  PutU32(&s, v);
  return s;
}
std::string U64(uint64_t v) {
  std::string s;
  PutU64(&s, v);
  return s;
}
std::string Time(uint32_t sec, uint32_t nsec) { return U32(sec) + U32(nsec); }

std::string Fields(const std::vector<std::pair<std::string, std::string>>& fields) {
  std::string h;
  for (const auto& [name, value] : fields) {
    PutU32(&h, static_cast<uint32_t>(name.size() + 1 + value.size()));
    h += name + "=" + value;
  }
  return h;
}

std::string Record(const std::vector<std::pair<std::string, std::string>>& header,
                   const std::string& data) {
  std::string h = Fields(header);
  std::string r;
  PutU32(&r, static_cast<uint32_t>(h.size()));
  r += h;
  PutU32(&r, static_cast<uint32_t>(data.size()));
  r += data;
  return r;
}

struct BagConnection {
  uint32_t id;
  std::string topic, type, definition;
};
struct BagMessage {
  uint32_t conn;
  uint32_t sec, nsec;
  std::string data;
};

struct BagWriterOptions {
  std::string compression = "none";  // none, bz2, lz4
  size_t messages_per_chunk = 50;
  bool connections_in_chunks = true;
  bool index_section = true;  // false: as left by a recorder that was killed (index_pos 0)
};

std::string Compress(const std::string& compression, const std::string& plain) {
  if (compression == "bz2") {
    std::string out(plain.size() + plain.size() / 100 + 600, '\0');
    unsigned int n = static_cast<unsigned int>(out.size());
    EXPECT_EQ(BZ2_bzBuffToBuffCompress(out.data(), &n, const_cast<char*>(plain.data()),
                                       static_cast<unsigned int>(plain.size()), 9, 0, 0),
              BZ_OK);
    out.resize(n);
    return out;
  }
  if (compression == "lz4") {
    std::string out(LZ4F_compressFrameBound(plain.size(), nullptr), '\0');
    size_t n = LZ4F_compressFrame(out.data(), out.size(), plain.data(), plain.size(), nullptr);
    EXPECT_FALSE(LZ4F_isError(n));
    out.resize(n);
    return out;
  }
  return plain;
}

std::string WriteBag(const std::vector<BagConnection>& conns, const std::vector<BagMessage>& msgs,
                     const BagWriterOptions& opt) {
  auto conn_record = [](const BagConnection& c) {
    return Record({{"op", std::string(1, '\x07')}, {"conn", U32(c.id)}, {"topic", c.topic}},
                  Fields({{"topic", c.topic},
                          {"type", c.type},
                          {"md5sum", "0123456789abcdef0123456789abcdef"},
                          {"message_definition", c.definition},
                          {"callerid", "/test_node"},
                          {"latching", "0"}}));
  };
  std::map<uint32_t, const BagConnection*> by_id;
  for (const BagConnection& c : conns) by_id[c.id] = &c;

  std::string out = "#ROSBAG V2.0\n";
  size_t index_pos_at = 0;
  {
    std::string header = Fields({{"op", std::string(1, '\x03')},
                                 {"index_pos", U64(0)},
                                 {"conn_count", U32(static_cast<uint32_t>(conns.size()))},
                                 {"chunk_count", U32(0)}});
    // Where the index_pos value lies, to patch it at the end.
    const size_t field = header.find("index_pos=");
    index_pos_at = out.size() + 4 + field + 10;
    PutU32(&out, static_cast<uint32_t>(header.size()));
    out += header;
    std::string padding(4096 - (out.size() + 4 - 13), ' ');
    PutU32(&out, static_cast<uint32_t>(padding.size()));
    out += padding;
  }
  std::string chunk_infos;
  for (size_t first = 0; first < msgs.size(); first += opt.messages_per_chunk) {
    size_t last = std::min(msgs.size(), first + opt.messages_per_chunk);
    std::string plain;
    std::map<uint32_t, std::string> index_entries;
    std::map<uint32_t, uint32_t> counts;
    for (size_t i = first; i < last; ++i) {
      const BagMessage& m = msgs[i];
      if (opt.connections_in_chunks && counts.count(m.conn) == 0 && by_id.count(m.conn))
        plain += conn_record(*by_id[m.conn]);
      index_entries[m.conn] += Time(m.sec, m.nsec) + U32(static_cast<uint32_t>(plain.size()));
      ++counts[m.conn];
      plain += Record(
          {{"op", std::string(1, '\x02')}, {"conn", U32(m.conn)}, {"time", Time(m.sec, m.nsec)}},
          m.data);
    }
    uint64_t chunk_pos = out.size();
    out += Record({{"op", std::string(1, '\x05')},
                   {"compression", opt.compression},
                   {"size", U32(static_cast<uint32_t>(plain.size()))}},
                  Compress(opt.compression, plain));
    std::string info_data;
    for (const auto& [conn, entries] : index_entries) {
      out += Record({{"op", std::string(1, '\x04')},
                     {"ver", U32(1)},
                     {"conn", U32(conn)},
                     {"count", U32(counts[conn])}},
                    entries);
      info_data += U32(conn) + U32(counts[conn]);
    }
    chunk_infos += Record({{"op", std::string(1, '\x06')},
                           {"ver", U32(1)},
                           {"chunk_pos", U64(chunk_pos)},
                           {"start_time", Time(msgs[first].sec, msgs[first].nsec)},
                           {"end_time", Time(msgs[last - 1].sec, msgs[last - 1].nsec)},
                           {"count", U32(static_cast<uint32_t>(index_entries.size()))}},
                          info_data);
  }
  if (opt.index_section) {
    uint64_t index_pos = out.size();
    for (const BagConnection& c : conns) out += conn_record(c);
    out += chunk_infos;
    std::memcpy(&out[index_pos_at], &index_pos, 8);
  }
  return out;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// ---------------------------------------------------------------------------------------------
// Message content: a custom VN-100 type carrying the raw sentence, a custom GPS type, a log
// topic and a topic with nothing usable.

std::string WithChecksum(const std::string& body) {
  uint8_t cs = 0;
  for (char c : body) cs ^= static_cast<uint8_t>(c);
  char tail[8];
  std::snprintf(tail, sizeof(tail), "*%02X", cs);
  return "$" + body + tail;
}

std::string Str(const std::string& s) { return U32(static_cast<uint32_t>(s.size())) + s; }
std::string F64(double v) { return std::string(reinterpret_cast<const char*>(&v), 8); }
std::string HeaderBytes(uint32_t seq, uint32_t sec, uint32_t nsec, const std::string& frame) {
  return U32(seq) + Time(sec, nsec) + Str(frame);
}

constexpr char kStdHeader[] =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";

constexpr uint32_t kStartSec = 1711303183;  // 2024-03-24 17:59:43 UTC
constexpr int kImuCount = 200;
constexpr int kGpsCount = 5;

struct TestBag {
  std::vector<BagConnection> conns;
  std::vector<BagMessage> msgs;
};

double ImuGyroZ(int i) { return 0.001 * i - 0.05; }

TestBag MakeTestBag() {
  TestBag b;
  b.conns.push_back({0, "/imu", "test_vn/Vectornav",
                     std::string("Header header\n"
                                 "uint8 MODEL=100 # a constant\n"
                                 "float64[3] gyro\n"
                                 "string vnymr_read\n") +
                         kStdHeader});
  b.conns.push_back({1, "/gps", "test_gps/Customgps",
                     std::string("Header header\nfloat64 latitude\nfloat64 longitude\n"
                                 "float64 altitude\nuint8 zone\nstring letter\nfloat64 hdop\n"
                                 "string gpgga_read\n") +
                         kStdHeader});
  b.conns.push_back({2, "/rosout", "rosgraph_msgs/Log",
                     std::string("byte INFO=2\nHeader header\nbyte level\nstring name\n"
                                 "string msg\n") +
                         kStdHeader});
  b.conns.push_back({3, "/status", "test_misc/Status", "uint32 code\nbool busy\n"});
  b.msgs.push_back({2, kStartSec, 1000,
                    HeaderBytes(0, kStartSec, 0, "") + std::string(1, '\x02') + Str("/record") +
                        Str("Subscribing to /imu")});
  for (int i = 0; i < kImuCount; ++i) {
    uint32_t nsec = static_cast<uint32_t>((i % 40) * 25000000 + 5000000);
    uint32_t sec = kStartSec + static_cast<uint32_t>(i / 40);
    char body[200];
    std::snprintf(body, sizeof(body),
                  "VNYMR,%+08.3f,+000.672,-003.275,+00.3535,+00.1071,-00.1040,+00.107,+00.545,"
                  "-09.926,+00.000383,+00.000857,%+010.6f",
                  -15.739 + 0.01 * i, ImuGyroZ(i));
    std::string data = HeaderBytes(static_cast<uint32_t>(i), sec, nsec - 1000000, "imu1_frame") +
                       F64(0.000383) + F64(0.000857) + F64(ImuGyroZ(i)) +
                       Str(WithChecksum(body) + "\r\n");
    b.msgs.push_back({0, sec, nsec, data});
    if (i % 40 == 20 && i / 40 < kGpsCount) {
      int k = i / 40;
      char gga[160];
      std::snprintf(gga, sizeof(gga),
                    "GPGGA,1759%02d.000,4220.%04d,N,07105.3687,W,1,08,1.0,10.5,M,-33.8,M,,0000",
                    43 + k, 2261 + 10 * k);
      std::string g = HeaderBytes(static_cast<uint32_t>(k), sec, nsec + 100, "GPS1_Frame") +
                      F64(42.337101 + 1.6e-4 * k) + F64(-71.089478) + F64(10.5) +
                      std::string(1, '\x13') + Str("T") + F64(1.0) + Str(WithChecksum(gga));
      b.msgs.push_back({1, sec, nsec + 200, g});
    }
    if (i % 50 == 0) b.msgs.push_back({3, sec, nsec + 300, U32(42) + std::string(1, '\x01')});
  }
  return b;
}

Status ReadBag(const std::string& path, Drive* drive) {
  DriveBuilder builder(drive);
  Status s = ReadRos1Bag(path, ReadOptions{}, &builder);
  builder.Finish();
  return s;
}

std::string AllNotes(const Drive& d) {
  std::string s;
  for (const std::string& n : d.notes) s += n + "\n";
  return s;
}
std::string AllRejects(const Drive& d) {
  std::string s;
  for (const RejectedLine& r : d.rejects)
    s += r.source + ":" + std::to_string(r.line) + ": " + r.reason + "\n";
  return s;
}

class Ros1BagTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& bytes) {
    std::string path = dir_.File(name);
    WriteFile(path, bytes);
    return path;
  }
  testing::TempDir dir_;
};

TEST_F(Ros1BagTest, ReadsCustomTypesFromTheirDefinitions) {
  TestBag b = MakeTestBag();
  std::string path = Write("plain.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{}));
  Drive d;
  Status s = ReadBag(path, &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount)) << AllRejects(d);
  EXPECT_EQ(d.gps.size(), static_cast<size_t>(kGpsCount)) << AllRejects(d);
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
  ASSERT_EQ(d.sources.size(), 1u);
  EXPECT_EQ(d.sources[0], path);
  ASSERT_FALSE(d.imu.empty());
  EXPECT_NEAR(d.imu[0].gyro_rad_s.z(), ImuGyroZ(0), 1e-9);
  EXPECT_NEAR(d.imu[0].accel_m_s2.z(), -9.926, 1e-9);
  EXPECT_NEAR(d.imu[0].mag_gauss.x(), 0.3535, 1e-9);
  EXPECT_NEAR(d.imu[123].gyro_rad_s.z(), ImuGyroZ(123), 1e-9);
  // Receive times come from the messages (header stamp 1 ms before the record time).
  EXPECT_NEAR(d.imu[0].t_s, kStartSec + 0.005, 0.0015);
  EXPECT_NEAR(d.imu.back().t_s - d.imu.front().t_s, (kImuCount - 1) * 0.025, 1e-6);
  ASSERT_FALSE(d.gps.empty());
  EXPECT_NEAR(d.gps[0].lat_deg, 42 + 20.2261 / 60, 1e-9);
  EXPECT_NEAR(d.gps[0].lon_deg, -(71 + 5.3687 / 60), 1e-9);
  const std::string notes = AllNotes(d);
  EXPECT_THAT(notes, HasSubstr(path + ": topic /rosout (rosgraph_msgs/Log) ignored"));
  EXPECT_THAT(notes, HasSubstr("/status (test_misc/Status) ignored"));
}

// A connection without its definition: the .msg files given with --msg-path describe it.
TEST_F(Ros1BagTest, DefinitionsMissingFromTheBagComeFromMsgFiles) {
  TestBag b = MakeTestBag();
  const std::filesystem::path defs = dir_.path() / "defs";
  for (int c : {0, 1}) {
    const std::string type = b.conns[c].type;
    const std::string def = b.conns[c].definition;
    const std::filesystem::path file =
        defs / type.substr(0, type.find('/')) / "msg" / (type.substr(type.find('/') + 1) + ".msg");
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file) << def.substr(0, def.find("====="));
    b.conns[c].definition.clear();
  }
  std::filesystem::create_directories(dir_.path() / "bag");
  const std::string path = Write("bag/no_defs.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{}));
  Drive without;
  ReadBag(path, &without);
  EXPECT_TRUE(without.imu.empty() && without.gps.empty()) << AllNotes(without);
  EXPECT_THAT(AllNotes(without),
              HasSubstr("no definition of test_vn/Vectornav in the bag (looked in: "));
  Drive d;
  DriveBuilder builder(&d);
  ReadOptions options;
  options.msg_paths = {defs.string()};
  Status s = ReadRos1Bag(path, options, &builder);
  builder.Finish();
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount)) << AllRejects(d);
  EXPECT_EQ(d.gps.size(), static_cast<size_t>(kGpsCount)) << AllRejects(d);
  EXPECT_THAT(AllNotes(d), HasSubstr("definition from " + (defs / "test_vn").string()));
}

TEST_F(Ros1BagTest, ChosenByContentThroughReadRecordings) {
  TestBag b = MakeTestBag();
  BagWriterOptions opt;
  opt.compression = "lz4";
  // No .bag suffix: the content decides.
  std::string path = Write("recording.dat", WriteBag(b.conns, b.msgs, opt));
  EXPECT_EQ(DetectFormat(path), Format::kRos1Bag);
  Drive d;
  Status s = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount));
  EXPECT_EQ(d.gps.size(), static_cast<size_t>(kGpsCount));
}

// sensor_msgs/Imu + MagneticField (tesla) on their own topics and NavSatFix. The MagneticField
// connection stores no definition (as some tools write them): the built-in types stand in.
TEST_F(Ros1BagTest, StandardSensorMessages) {
  const std::string header = kStdHeader;
  const std::string vec3 =
      "================================================================================\n"
      "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
  const std::string imu_def =
      std::string(
          "Header header\ngeometry_msgs/Quaternion orientation\n"
          "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
          "float64[9] angular_velocity_covariance\n"
          "geometry_msgs/Vector3 linear_acceleration\n"
          "float64[9] linear_acceleration_covariance\n") +
      header +
      "================================================================================\n"
      "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n" +
      vec3;
  const std::string fix_def =
      std::string(
          "uint8 COVARIANCE_TYPE_UNKNOWN=0\nHeader header\nNavSatStatus status\n"
          "float64 latitude\nfloat64 longitude\nfloat64 altitude\n"
          "float64[9] position_covariance\nuint8 position_covariance_type\n") +
      header +
      "================================================================================\n"
      "MSG: sensor_msgs/NavSatStatus\nint8 STATUS_FIX=0\nint8 status\nuint16 service\n";
  std::vector<BagConnection> conns = {
      {0, "/imu/data", "sensor_msgs/Imu", imu_def},
      {1, "/imu/mag", "sensor_msgs/MagneticField", ""},
      {2, "/fix", "sensor_msgs/NavSatFix", fix_def},
  };
  std::vector<BagMessage> msgs;
  std::string zeros9;
  for (int k = 0; k < 9; ++k) zeros9 += F64(0);
  const int n = 80;
  for (int i = 0; i < n; ++i) {
    uint32_t sec = kStartSec + static_cast<uint32_t>(i / 40);
    uint32_t nsec = static_cast<uint32_t>((i % 40) * 25000000);
    std::string h = HeaderBytes(static_cast<uint32_t>(i), sec, nsec, "imu");
    msgs.push_back({0, sec, nsec + 500,
                    h + F64(0) + F64(0) + F64(0) + F64(1) + zeros9 + F64(0.01) + F64(0.02) +
                        F64(0.001 * i) + zeros9 + F64(0.1) + F64(0.2) + F64(-9.8) + zeros9});
    msgs.push_back({1, sec, nsec + 700, h + F64(2.5e-5) + F64(-1e-5) + F64(3e-5) + zeros9});
    if (i % 40 == 0) {
      msgs.push_back({2, sec, nsec + 900,
                      HeaderBytes(static_cast<uint32_t>(i), sec, nsec, "gps") +
                          std::string(1, '\0') + std::string("\x01\x00", 2) + F64(42.3371) +
                          F64(-71.0895) + F64(10.5) + zeros9 + std::string(1, '\0')});
    }
  }
  Drive d;
  Status s = ReadBag(Write("std.bag", WriteBag(conns, msgs, BagWriterOptions{})), &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
  ASSERT_EQ(d.imu.size(), static_cast<size_t>(n)) << AllNotes(d);
  EXPECT_NEAR(d.imu[5].gyro_rad_s.z(), 0.005, 1e-12);
  EXPECT_NEAR(d.imu[5].accel_m_s2.z(), -9.8, 1e-12);
  EXPECT_NEAR(d.imu[5].yaw_rad, 0.0, 1e-12);  // identity quaternion
  // Joined from the MagneticField topic, tesla turned into gauss.
  EXPECT_NEAR(d.imu[5].mag_gauss.x(), 0.25, 1e-9) << AllNotes(d);
  EXPECT_NEAR(d.imu[5].mag_gauss.z(), 0.30, 1e-9);
  ASSERT_EQ(d.gps.size(), 2u);
  EXPECT_NEAR(d.gps[0].lat_deg, 42.3371, 1e-6);
  EXPECT_NEAR(d.gps[1].lon_deg, -71.0895, 1e-6);
}

TEST_F(Ros1BagTest, CompressedChunksDecodeLikeUncompressed) {
  TestBag b = MakeTestBag();
  Drive plain;
  ASSERT_TRUE(
      ReadBag(Write("none.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{})), &plain).ok());
  for (const char* compression : {"bz2", "lz4"}) {
    BagWriterOptions opt;
    opt.compression = compression;
    std::string bytes = WriteBag(b.conns, b.msgs, opt);
    Drive d;
    Status s = ReadBag(Write(std::string(compression) + ".bag", bytes), &d);
    ASSERT_TRUE(s.ok()) << compression << ": " << s.message();
    EXPECT_TRUE(d.rejects.empty()) << compression << ": " << AllRejects(d);
    ASSERT_EQ(d.imu.size(), plain.imu.size()) << compression;
    ASSERT_EQ(d.gps.size(), plain.gps.size()) << compression;
    ASSERT_EQ(d.lines.size(), plain.lines.size()) << compression;
    for (size_t i = 0; i < d.lines.size(); ++i) {
      EXPECT_EQ(d.lines[i].t_ns, plain.lines[i].t_ns) << compression << " line " << i;
      EXPECT_EQ(d.lines[i].text, plain.lines[i].text) << compression << " line " << i;
    }
    for (size_t i = 0; i < d.imu.size(); ++i) {
      EXPECT_EQ(d.imu[i].t_s, plain.imu[i].t_s);
      EXPECT_EQ(d.imu[i].gyro_rad_s, plain.imu[i].gyro_rad_s);
    }
  }
}

TEST_F(Ros1BagTest, ConnectionsOnlyInTheIndexSection) {
  TestBag b = MakeTestBag();
  BagWriterOptions opt;
  opt.connections_in_chunks = false;
  Drive d;
  ASSERT_TRUE(ReadBag(Write("index_only.bag", WriteBag(b.conns, b.msgs, opt)), &d).ok());
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount));
  EXPECT_EQ(d.gps.size(), static_cast<size_t>(kGpsCount));
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
}

TEST_F(Ros1BagTest, BagWithoutIndexSection) {
  TestBag b = MakeTestBag();
  BagWriterOptions opt;
  opt.index_section = false;
  opt.compression = "lz4";
  Drive d;
  ASSERT_TRUE(ReadBag(Write("unindexed.bag", WriteBag(b.conns, b.msgs, opt)), &d).ok());
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount));
  EXPECT_EQ(d.gps.size(), static_cast<size_t>(kGpsCount));
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
}

TEST_F(Ros1BagTest, MessageWithoutConnectionAnywhereIsRejected) {
  TestBag b = MakeTestBag();
  b.msgs.push_back({9, kStartSec + 10, 0, "xyz"});
  Drive d;
  ASSERT_TRUE(ReadBag(Write("orphan.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{})), &d).ok());
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount));
  ASSERT_EQ(d.rejects.size(), 1u);
  EXPECT_THAT(d.rejects[0].reason, HasSubstr("connection 9"));
}

TEST_F(Ros1BagTest, TruncatedBagKeepsWhatWasRead) {
  TestBag b = MakeTestBag();
  const std::string full = WriteBag(b.conns, b.msgs, BagWriterOptions{});
  // Cut in the middle of the third chunk: the first two chunks (100 messages) survive whole.
  size_t cut = full.size() * 45 / 100;
  std::string path = Write("cut.bag", full.substr(0, cut));
  Drive d;
  Status s = ReadBag(path, &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_GT(d.imu.size(), 50u);
  EXPECT_LT(d.imu.size(), static_cast<size_t>(kImuCount));
  bool found = false;
  for (const RejectedLine& r : d.rejects)
    if (r.reason.find("truncated at byte offset " + std::to_string(cut)) != std::string::npos)
      found = true;
  EXPECT_TRUE(found) << AllRejects(d);

  // Compressed: the cut chunk is lost, the ones before it are kept.
  BagWriterOptions opt;
  opt.compression = "bz2";
  const std::string bz = WriteBag(b.conns, b.msgs, opt);
  Drive dz;
  ASSERT_TRUE(ReadBag(Write("cut_bz2.bag", bz.substr(0, bz.size() * 60 / 100)), &dz).ok());
  EXPECT_GT(dz.imu.size(), 0u);
  EXPECT_LT(dz.imu.size(), static_cast<size_t>(kImuCount));
  EXPECT_THAT(AllRejects(dz), HasSubstr("truncated"));
}

TEST_F(Ros1BagTest, TruncatedBeforeAnyMessageIsAnError) {
  TestBag b = MakeTestBag();
  const std::string full = WriteBag(b.conns, b.msgs, BagWriterOptions{});
  const size_t first_chunk = 13 + 4096;
  for (size_t cut :
       {size_t{5}, size_t{13}, size_t{40}, size_t{4096}, first_chunk, first_chunk + 100}) {
    std::string path = Write("early.bag", full.substr(0, cut));
    Drive d;
    Status s = ReadBag(path, &d);
    EXPECT_FALSE(s.ok()) << "cut at " << cut;
    EXPECT_THAT(s.message(), HasSubstr(path)) << "cut at " << cut;
  }
}

TEST_F(Ros1BagTest, EveryCutPointIsHandled) {
  TestBag b = MakeTestBag();
  for (const char* compression : {"none", "lz4"}) {
    BagWriterOptions opt;
    opt.compression = compression;
    opt.messages_per_chunk = 30;
    const std::string full = WriteBag(b.conns, b.msgs, opt);
    std::string path = dir_.File("every.bag");
    size_t last = 0;
    for (size_t cut = 0; cut < full.size(); cut += cut < 4400 ? 37 : 397) {
      WriteFile(path, full.substr(0, cut));
      Drive d;
      Status s = ReadBag(path, &d);
      if (s.ok()) {
        EXPECT_LE(d.imu.size(), static_cast<size_t>(kImuCount));
        EXPECT_GE(d.imu.size(), last) << "cut at " << cut;  // a longer file never gives less
        last = d.imu.size();
        if (cut > 13) {
          EXPECT_FALSE(d.rejects.empty()) << "cut at " << cut;
        }
      } else {
        EXPECT_EQ(last, 0u) << "error after messages were readable, cut at " << cut;
        EXPECT_THAT(s.message(), HasSubstr(path));
      }
    }
    EXPECT_GT(last, 150u) << compression;
  }
}

TEST_F(Ros1BagTest, CorruptRecordHeaderInsideChunk) {
  TestBag b = MakeTestBag();
  std::string bytes = WriteBag(b.conns, b.msgs, BagWriterOptions{});
  // The second chunk's first inner record: corrupt its first header field length.
  size_t second_chunk = bytes.find("compression=none", bytes.find("compression=none") + 1);
  ASSERT_NE(second_chunk, std::string::npos);
  // The first inner record's first header field; its length lies in the 4 bytes before it.
  size_t inner = bytes.find("op=", second_chunk + 20);
  ASSERT_NE(inner, std::string::npos);
  uint32_t bad = 0x7FFFFFFF;
  std::memcpy(&bytes[inner - 4], &bad, 4);
  Drive d;
  Status s = ReadBag(Write("corrupt.bag", bytes), &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_THAT(AllRejects(d), HasSubstr("corrupt record inside chunk at byte offset"));
  // The rest of the damaged chunk is lost; the other chunks are read.
  EXPECT_GT(d.imu.size(), 100u);
  EXPECT_LT(d.imu.size(), static_cast<size_t>(kImuCount));
}

TEST_F(Ros1BagTest, CorruptTopLevelRecordResynchronisesOnIndexedChunks) {
  TestBag b = MakeTestBag();
  std::string bytes = WriteBag(b.conns, b.msgs, BagWriterOptions{});
  size_t second_chunk = bytes.find("compression=none", bytes.find("compression=none") + 1);
  // The chunk header's fields are op, compression, size: the record starts 4 (header_len) +
  // 4 (field length) + 4 ("op=" and its byte) + 4 (field length) bytes before "compression=".
  size_t record = second_chunk - 16;
  ASSERT_EQ(bytes.substr(record + 8, 3), "op=");
  bytes[record + 8] = 'X';  // the field is now "Xp=": the record has no op
  Drive d;
  Status s = ReadBag(Write("corrupt_top.bag", bytes), &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_THAT(AllRejects(d), HasSubstr("corrupt record at byte offset " + std::to_string(record)));
  size_t imu_in_second_chunk = 0;
  for (size_t i = 50; i < 100; ++i) imu_in_second_chunk += b.msgs[i].conn == 0;
  EXPECT_EQ(d.imu.size(), kImuCount - imu_in_second_chunk)
      << "the messages of the damaged chunk are lost, the others kept";
}

TEST_F(Ros1BagTest, MessageShorterThanItsDefinition) {
  TestBag b = MakeTestBag();
  // Every third IMU message loses its last 10 bytes (inside the sentence string).
  int imu_seen = 0;
  for (BagMessage& m : b.msgs) {
    if (m.conn != 0) continue;
    if (imu_seen++ % 3 == 0) m.data.resize(m.data.size() - 10);
  }
  Drive d;
  ASSERT_TRUE(ReadBag(Write("short.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{})), &d).ok());
  const size_t damaged = (kImuCount + 2) / 3;
  EXPECT_EQ(d.imu.size(), kImuCount - damaged);
  size_t short_rejects = 0;
  for (const RejectedLine& r : d.rejects) {
    if (r.reason.find("does not match its definition") == std::string::npos) continue;
    ++short_rejects;
    EXPECT_THAT(r.source, HasSubstr("short.bag /imu"));
    EXPECT_EQ((r.line - 1) % 3, 0) << "message index is 1-based within the topic";
  }
  EXPECT_EQ(short_rejects, damaged);
}

TEST_F(Ros1BagTest, SameTypeNameDifferentDefinitionsPerConnection) {
  // Two recordings merged into one bag with different versions of the same custom type: each
  // connection is decoded with its own definition.
  TestBag b = MakeTestBag();
  BagConnection old_imu{7, "/imu_old", "test_vn/Vectornav",
                        std::string("Header header\nstring vnymr_read\n") + kStdHeader};
  b.conns.push_back(old_imu);
  std::string sentence = WithChecksum(
      "VNYMR,+010.000,+000.672,-003.275,+00.3535,+00.1071,-00.1040,+00.107,+00.545,-09.926,"
      "+00.000383,+00.000857,+00.000100");
  b.msgs.push_back(
      {7, kStartSec + 20, 0, HeaderBytes(0, kStartSec + 20, 0, "imu1_frame") + Str(sentence)});
  Drive d;
  ASSERT_TRUE(
      ReadBag(Write("two_defs.bag", WriteBag(b.conns, b.msgs, BagWriterOptions{})), &d).ok());
  EXPECT_EQ(d.imu.size(), static_cast<size_t>(kImuCount + 1));
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
}

TEST_F(Ros1BagTest, NotABag) {
  std::mt19937 rng(7);
  std::string garbage(5000, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"garbage.bag", garbage},
      {"empty.bag", ""},
      {"text.bag", "$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,,*70\n"},
      {"v12.bag", "#ROSBAG V1.2\n" + garbage},
      {"magic_only.bag", "#ROSBAG V2.0\n"},
      {"no_messages.bag", WriteBag(MakeTestBag().conns, {}, BagWriterOptions{})},
      {"magic_garbage.bag", "#ROSBAG V2.0\n" + garbage},
  };
  for (const auto& [name, bytes] : cases) {
    std::string path = Write(name, bytes);
    Drive d;
    Status s = ReadBag(path, &d);
    if (name == "no_messages.bag") {
      // A bag with no records is well formed: nothing to read, and the report says so.
      EXPECT_TRUE(s.ok()) << s.message();
      EXPECT_THAT(AllNotes(d), HasSubstr("no messages"));
      continue;
    }
    EXPECT_FALSE(s.ok()) << name;
    EXPECT_THAT(s.message(), HasSubstr(path)) << name;
    EXPECT_TRUE(d.imu.empty() && d.gps.empty()) << name;
  }
  Drive d;
  Status s = ReadBag(Write("v12b.bag", "#ROSBAG V1.2\nxx"), &d);
  EXPECT_THAT(s.message(), HasSubstr("1.2"));
  Status missing = ReadBag(dir_.File("does_not_exist.bag"), &d);
  EXPECT_FALSE(missing.ok());
}

TEST_F(Ros1BagTest, RandomDamageNeverCrashes) {
  TestBag b = MakeTestBag();
  BagWriterOptions opt;
  opt.messages_per_chunk = 40;
  const std::string clean = WriteBag(b.conns, b.msgs, opt);
  std::mt19937 rng(1234);
  std::string path = dir_.File("damaged.bag");
  for (int trial = 0; trial < 60; ++trial) {
    std::string bytes = clean;
    int flips = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < flips; ++k) {
      size_t at = 13 + rng() % (bytes.size() - 13);
      bytes[at] = static_cast<char>(rng());
    }
    WriteFile(path, bytes);
    Drive d;
    Status s = ReadBag(path, &d);
    EXPECT_LE(d.imu.size(), static_cast<size_t>(kImuCount) + 1) << "trial " << trial;
    if (!s.ok()) {
      EXPECT_THAT(s.message(), HasSubstr(path));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Real recordings.

// The first data row of a CSV as column name -> text.
std::map<std::string, std::string> FirstCsvRow(const std::string& path) {
  std::ifstream f(path);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  std::map<std::string, std::string> out;
  std::stringstream hs(header), rs(row);
  std::string name, value;
  while (std::getline(hs, name, ',') && std::getline(rs, value, ',')) out[name] = value;
  return out;
}

TEST(Ros1BagRealTest, Freecode23CircleImuMatchesItsCsv) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/circle/circle_imu.bag");
  const std::string bag = testing::SharedDataset("nu-s24-freecode23/circle/circle_imu.bag");
  Drive d;
  Status s = ReadBag(bag, &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(d.imu.size(), 6001u);
  EXPECT_EQ(d.gps.size(), 0u);
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
  ASSERT_FALSE(d.imu.empty());
  auto row = FirstCsvRow(testing::SharedDataset("nu-s24-freecode23/circle/circle_imu.csv"));
  const ImuSample& first = d.imu.front();
  EXPECT_NEAR(first.t_s, std::stod(row["stamp"]), 1e-4);
  EXPECT_NEAR(first.yaw_rad, std::stod(row["yaw"]) * M_PI / 180, 1e-9);
  EXPECT_NEAR(first.pitch_rad, std::stod(row["pitch"]) * M_PI / 180, 1e-9);
  EXPECT_NEAR(first.roll_rad, std::stod(row["roll"]) * M_PI / 180, 1e-9);
  EXPECT_NEAR(first.gyro_rad_s.x(), std::stod(row["gyro_x"]), 1e-9);
  EXPECT_NEAR(first.gyro_rad_s.y(), std::stod(row["gyro_y"]), 1e-9);
  EXPECT_NEAR(first.gyro_rad_s.z(), std::stod(row["gyro_z"]), 1e-9);
  EXPECT_NEAR(first.accel_m_s2.x(), std::stod(row["accel_x"]), 1e-9);
  EXPECT_NEAR(first.accel_m_s2.z(), std::stod(row["accel_z"]), 1e-9);
  EXPECT_NEAR(first.mag_gauss.x(), std::stod(row["mag_x"]), 1e-9);
  EXPECT_NEAR(first.mag_gauss.y(), std::stod(row["mag_y"]), 1e-9);
  EXPECT_NEAR(first.mag_gauss.z(), std::stod(row["mag_z"]), 1e-9);
  EXPECT_NEAR(d.imu.back().t_s - first.t_s, 150.0, 0.1);
}

struct GpsBagCase {
  const char* bag;
  const char* csv;
  size_t messages;  // in the bag
};

TEST(Ros1BagRealTest, Freecode23GpsBagsMatchTheirCsv) {
  const GpsBagCase cases[] = {
      {"nu-s24-freecode23/circle/circle_gps.bag", "nu-s24-freecode23/circle/circle_gps.csv", 147},
      {"nu-s24-freecode23/first_test/town_gps.bag", "nu-s24-freecode23/first_test/town_gps.csv",
       664},
      {"nu-s24-freecode23/town/town_gps.bag", "nu-s24-freecode23/town/town_gps.csv", 671},
  };
  for (const GpsBagCase& c : cases) {
    SCOPED_TRACE(c.bag);
    if (!std::filesystem::exists(testing::SharedDataset(c.bag))) continue;
    Drive d;
    Status s = ReadBag(testing::SharedDataset(c.bag), &d);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(d.imu.size(), 0u);
    // Every message is a distinct fix.
    EXPECT_EQ(d.gps.size(), c.messages);
    EXPECT_EQ(d.duplicates_dropped + d.no_fix_count, 0u);
    EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
    ASSERT_FALSE(d.gps.empty());
    auto row = FirstCsvRow(testing::SharedDataset(c.csv));
    EXPECT_NEAR(d.gps.front().lat_deg, std::stod(row["latitude"]), 1e-9);
    EXPECT_NEAR(d.gps.front().lon_deg, std::stod(row["longitude"]), 1e-9);
    EXPECT_NEAR(d.gps.front().alt_m, std::stod(row["altitude"]), 1e-9);
    EXPECT_NEAR(d.gps.front().t_s, std::stod(row["stamp"]), 1e-4);
  }
}

TEST(Ros1BagRealTest, MuhammadrafikhCirclesBag) {
  NAVFUSE_REQUIRE_DATASET("nu-f23-muhammadrafikh-circles/data_going_in_circles.bag");
  const std::string bag =
      testing::SharedDataset("nu-f23-muhammadrafikh-circles/data_going_in_circles.bag");
  Drive d;
  Status s = ReadBag(bag, &d);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(d.imu.size(), 5445u);
  EXPECT_EQ(d.gps.size(), 85u);
  EXPECT_TRUE(d.rejects.empty()) << AllRejects(d);
  EXPECT_THAT(AllNotes(d), HasSubstr(bag + ": topic /rosout (rosgraph_msgs/Log) ignored"));
  ASSERT_FALSE(d.imu.empty());
  // The raw sentence is used: gauss as the VN-100 sends it (the message's MagneticField is in
  // tesla). First sentence: $VNYMR,+175.357,+003.577,-000.379,-00.2386,-00.0146,+00.3129,
  // +00.628,+00.075,-09.622,-00.000669,-00.000511,+00.000483*60
  const ImuSample& first = d.imu.front();
  EXPECT_NEAR(first.yaw_rad, 175.357 * M_PI / 180, 1e-9);
  EXPECT_NEAR(first.mag_gauss.x(), -0.2386, 1e-9);
  EXPECT_NEAR(first.mag_gauss.z(), 0.3129, 1e-9);
  EXPECT_NEAR(first.accel_m_s2.z(), -9.622, 1e-9);
  EXPECT_NEAR(first.gyro_rad_s.x(), -0.000669, 1e-9);
  ASSERT_FALSE(d.gps.empty());
  // The GPS header stamp is UTC seconds of day; the receive time must still be Unix time.
  auto row = FirstCsvRow(
      testing::SharedDataset("nu-f23-muhammadrafikh-circles/data_going_in_circles/gps.csv"));
  EXPECT_NEAR(d.gps.front().t_s, std::stod(row["Time"]), 0.01);
  EXPECT_NEAR(d.gps.front().lat_deg, std::stod(row["Latitude"]), 1e-6);
  EXPECT_NEAR(d.gps.front().lon_deg, std::stod(row["Longitude"]), 1e-6);
}

// The bag and its CSV export give the same counts through the user's entry point.
TEST(Ros1BagRealTest, BagAndCsvExportAgree) {
  struct Case {
    std::string bag;
    std::vector<std::string> csvs;
    size_t imu, gps;
  };
  const Case cases[] = {
      {"nu-s24-freecode23/circle/circle_imu.bag",
       {"nu-s24-freecode23/circle/circle_imu.csv"},
       6001,
       0},
      {"nu-f23-muhammadrafikh-circles/data_going_in_circles.bag",
       {"nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv",
        "nu-f23-muhammadrafikh-circles/data_going_in_circles/gps.csv"},
       5445,
       85},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.bag);
    if (!std::filesystem::exists(testing::SharedDataset(c.bag))) continue;
    Drive from_bag, from_csv;
    Status s = ReadRecordings({testing::SharedDataset(c.bag)}, ReadOptions{}, &from_bag);
    ASSERT_TRUE(s.ok()) << s.message();
    std::vector<std::string> csvs;
    for (const std::string& rel : c.csvs) csvs.push_back(testing::SharedDataset(rel));
    s = ReadRecordings(csvs, ReadOptions{}, &from_csv);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(from_bag.imu.size(), c.imu);
    EXPECT_EQ(from_bag.gps.size(), c.gps);
    EXPECT_EQ(from_csv.imu.size(), from_bag.imu.size());
    EXPECT_EQ(from_csv.gps.size(), from_bag.gps.size());
    if (!from_bag.imu.empty() && !from_csv.imu.empty()) {
      EXPECT_NEAR(from_csv.imu.front().gyro_rad_s.z(), from_bag.imu.front().gyro_rad_s.z(), 1e-9);
      EXPECT_NEAR(from_csv.imu.front().mag_gauss.x(), from_bag.imu.front().mag_gauss.x(), 1e-6);
    }
  }
}

}  // namespace
}  // namespace navfuse
