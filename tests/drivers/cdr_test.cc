// DecodeCdr: layout (alignment, strings, sequences, arrays, endianness), flattened names, and
// that short or corrupt data is an error and never a read out of range.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/ros_message.h"
#include "tests/drivers/cdr_test_util.h"

namespace navfuse {
namespace {

using testing::CdrWriter;

MsgField F(std::string type, std::string name, MsgField::Array array = MsgField::Array::kNone,
           size_t fixed = 0) {
  MsgField f;
  f.type = std::move(type);
  f.name = std::move(name);
  f.array = array;
  f.fixed_size = fixed;
  return f;
}

// Every primitive, in an order that needs padding before each wider one.
MsgType MixedType() {
  MsgType t;
  t.full_name = "test_msgs/Mixed";
  t.fields = {F("uint8", "a"),   F("float64", "b"), F("bool", "c"),   F("int16", "d"),
              F("int32", "e"),   F("string", "s"),  F("int8", "g"),   F("uint64", "h"),
              F("float32", "i"), F("int64", "j"),   F("uint16", "k"), F("uint32", "l")};
  return t;
}

std::vector<uint8_t> MixedBytes(bool little) {
  CdrWriter w(little);
  w.U8(200).F64(-1.25).U8(1).Put<int16_t>(-300).I32(-70000).Str("IMU1_Frame").Put<int8_t>(-5);
  w.Put<uint64_t>(1729636347571434053ull).Put<float>(0.5f).Put<int64_t>(-42).Put<uint16_t>(65535);
  w.U32(4000000000u);
  return w.bytes();
}

void ExpectMixed(const FlatMessage& m) {
  ASSERT_EQ(m.names.size(), 12u);
  const std::vector<std::string> names{"a", "b", "c", "d", "e", "s", "g", "h", "i", "j", "k", "l"};
  EXPECT_EQ(m.names, names);
  EXPECT_EQ(m.values[0].number, 200);
  EXPECT_EQ(m.values[1].number, -1.25);
  EXPECT_EQ(m.values[2].number, 1);
  EXPECT_EQ(m.values[3].number, -300);
  EXPECT_EQ(m.values[4].number, -70000);
  EXPECT_TRUE(m.values[5].is_text);
  EXPECT_EQ(m.values[5].text, "IMU1_Frame");
  EXPECT_EQ(m.values[6].number, -5);
  EXPECT_EQ(m.values[7].number, 1729636347571434053.0);
  EXPECT_EQ(m.values[8].number, 0.5);
  EXPECT_EQ(m.values[9].number, -42);
  EXPECT_EQ(m.values[10].number, 65535);
  EXPECT_EQ(m.values[11].number, 4000000000.0);
  EXPECT_FALSE(m.values[0].is_text);
}

TEST(DecodeCdr, LittleEndianPrimitivesWithPadding) {
  MsgRegistry reg(RosDialect::kRos2);
  const std::vector<uint8_t> bytes = MixedBytes(true);
  // uint8 at 0, float64 padded to 8, bool at 16, int16 at 18, int32 at 20, string at 24 (4+11),
  // int8 at 39, uint64 padded to 40, float32 48, int64 56, uint16 64, uint32 68: 72 plus the
  // header.
  ASSERT_EQ(bytes.size(), 76u);
  FlatMessage m;
  Status st = DecodeCdr(reg, MixedType(), bytes.data(), bytes.size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  ExpectMixed(m);
}

TEST(DecodeCdr, BigEndian) {
  MsgRegistry reg(RosDialect::kRos2);
  const std::vector<uint8_t> bytes = MixedBytes(false);
  EXPECT_EQ(bytes[1], 0x00);
  FlatMessage m;
  Status st = DecodeCdr(reg, MixedType(), bytes.data(), bytes.size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  ExpectMixed(m);
}

TEST(DecodeCdr, ArraysSequencesAndBoundedTypes) {
  MsgType t;
  t.full_name = "test_msgs/Arrays";
  t.fields = {F("float64", "cov", MsgField::Array::kFixed, 3),
              F("int16", "seq", MsgField::Array::kDynamic),
              F("string", "names", MsgField::Array::kDynamic),
              F("string<=8", "bounded"),
              F("float32", "bseq", MsgField::Array::kDynamic),  // "float32[<=4]"
              F("uint8", "raw", MsgField::Array::kDynamic),
              F("char", "tag", MsgField::Array::kFixed, 4)};
  CdrWriter w;
  w.F64(1).F64(2).F64(3);
  w.U32(2).Put<int16_t>(-1).Put<int16_t>(7);
  w.U32(2).Str("x").Str("yz");
  w.Str("short");
  w.U32(1).Put<float>(2.5f);
  const std::string sentence = "$VNYMR,1,2,3*00";
  w.U32(static_cast<uint32_t>(sentence.size()));
  for (char c : sentence) w.U8(static_cast<uint8_t>(c));
  w.U8('a').U8('b').U8(0).U8(0);
  FlatMessage m;
  MsgRegistry reg(RosDialect::kRos2);
  Status st = DecodeCdr(reg, t, w.bytes().data(), w.bytes().size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::vector<std::string> names{"cov[0]",  "cov[1]",   "cov[2]",   "seq[0]",
                                       "seq[1]",  "names[0]", "names[1]", "bounded",
                                       "bseq[0]", "raw",      "tag"};
  EXPECT_EQ(m.names, names);
  EXPECT_EQ(m.values[2].number, 3);
  EXPECT_EQ(m.values[3].number, -1);
  EXPECT_EQ(m.values[4].number, 7);
  EXPECT_EQ(m.values[6].text, "yz");
  EXPECT_EQ(m.values[7].text, "short");
  EXPECT_EQ(m.values[8].number, 2.5);
  EXPECT_TRUE(m.values[9].is_text);
  EXPECT_EQ(m.values[9].text, sentence);
  EXPECT_EQ(m.values[10].text, "ab");
}

TEST(DecodeCdr, TimeWithoutDefinitionIsSecNanosec) {
  MsgType t;
  t.full_name = "test_msgs/Stamped";
  t.fields = {F("uint8", "flag"), F("builtin_interfaces/Time", "stamp")};
  CdrWriter w;
  w.U8(1).I32(1729636347).U32(571434053);
  FlatMessage m;
  MsgRegistry reg(RosDialect::kRos2);
  Status st = DecodeCdr(reg, t, w.bytes().data(), w.bytes().size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(m.names.size(), 3u);
  EXPECT_EQ(m.names[1], "stamp.sec");
  EXPECT_EQ(m.names[2], "stamp.nanosec");
  EXPECT_EQ(m.values[1].number, 1729636347);
  EXPECT_EQ(m.values[2].number, 571434053);
}

TEST(DecodeCdr, EveryTruncationIsAnError) {
  MsgRegistry reg(RosDialect::kRos2);
  const std::vector<uint8_t> bytes = MixedBytes(true);
  for (size_t n = 0; n < bytes.size(); ++n) {
    // A copy of exactly n bytes so that a read past the end is caught by the sanitizers.
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + n);
    FlatMessage m;
    Status st = DecodeCdr(reg, MixedType(), cut.data(), cut.size(), &m);
    EXPECT_FALSE(st.ok()) << "length " << n;
    EXPECT_TRUE(m.names.empty());
  }
}

TEST(DecodeCdr, CorruptLengthsAndHeaders) {
  MsgRegistry reg(RosDialect::kRos2);
  MsgType t;
  t.full_name = "test_msgs/S";
  t.fields = {F("string", "s")};
  FlatMessage m;
  {
    CdrWriter w;
    w.U32(0xFFFFFFF0u);
    Status st = DecodeCdr(reg, t, w.bytes().data(), w.bytes().size(), &m);
    EXPECT_FALSE(st.ok());
    EXPECT_NE(st.message().find("runs past the end"), std::string::npos) << st.message();
  }
  {
    MsgType seq;
    seq.full_name = "test_msgs/Seq";
    seq.fields = {F("float64", "v", MsgField::Array::kDynamic)};
    CdrWriter w;
    w.U32(0x7FFFFFFFu).F64(1);
    Status st = DecodeCdr(reg, seq, w.bytes().data(), w.bytes().size(), &m);
    EXPECT_FALSE(st.ok());
  }
  {
    const uint8_t xcdr2[] = {0x00, 0x07, 0x00, 0x00, 1, 0, 0, 0, 'a', 0};
    Status st = DecodeCdr(reg, t, xcdr2, sizeof xcdr2, &m);
    EXPECT_FALSE(st.ok());
    EXPECT_NE(st.message().find("encapsulation"), std::string::npos) << st.message();
  }
  {
    MsgType w;
    w.full_name = "test_msgs/W";
    w.fields = {F("wstring", "w")};
    CdrWriter cw;
    cw.U32(0);
    EXPECT_FALSE(DecodeCdr(reg, w, cw.bytes().data(), cw.bytes().size(), &m).ok());
  }
  {
    MsgType u;
    u.full_name = "test_msgs/U";
    u.fields = {F("other_msgs/Missing", "x")};
    CdrWriter cw;
    cw.U32(0);
    Status st = DecodeCdr(reg, u, cw.bytes().data(), cw.bytes().size(), &m);
    EXPECT_FALSE(st.ok());
    EXPECT_NE(st.message().find("other_msgs/Missing"), std::string::npos) << st.message();
  }
  EXPECT_FALSE(DecodeCdr(reg, t, nullptr, 0, &m).ok());
}

// Nested types through the registry: sensor_msgs/Imu from the known types.
TEST(DecodeCdr, KnownImuFlattensNestedNames) {
  MsgRegistry reg(RosDialect::kRos2);
  reg.AddKnownTypes();
  const MsgType* imu = reg.Find("sensor_msgs/Imu");
  ASSERT_NE(imu, nullptr);
  CdrWriter w;
  w.Header(1729636347, 500, "imu");
  for (double q : {0.1, 0.2, 0.3, 0.9}) w.F64(q);
  for (int i = 0; i < 9; ++i) w.F64(i);
  for (double g : {0.01, 0.02, 0.03}) w.F64(g);
  for (int i = 0; i < 9; ++i) w.F64(0);
  for (double a : {0.5, -0.2, -9.8}) w.F64(a);
  for (int i = 0; i < 9; ++i) w.F64(0);
  FlatMessage m;
  Status st = DecodeCdr(reg, *imu, w.bytes().data(), w.bytes().size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(m.names.size(), 3u + 4 + 9 + 3 + 9 + 3 + 9);
  EXPECT_EQ(m.names[0], "header.stamp.sec");
  EXPECT_EQ(m.names[1], "header.stamp.nanosec");
  EXPECT_EQ(m.names[2], "header.frame_id");
  EXPECT_EQ(m.values[2].text, "imu");
  EXPECT_EQ(m.names[6], "orientation.w");
  EXPECT_EQ(m.values[6].number, 0.9);
  EXPECT_EQ(m.names[11], "orientation_covariance[4]");
  EXPECT_EQ(m.values[11].number, 4);
  EXPECT_EQ(m.names[18], "angular_velocity.z");
  EXPECT_EQ(m.values[18].number, 0.03);
  EXPECT_EQ(m.names[30], "linear_acceleration.z");
  EXPECT_EQ(m.values[30].number, -9.8);
}

TEST(KnownRosTypes, DatasetTypesAreKnown) {
  MsgRegistry reg(RosDialect::kRos2);
  reg.AddKnownTypes();
  for (const char* name :
       {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Vector3",
        "geometry_msgs/Quaternion", "sensor_msgs/Imu", "sensor_msgs/MagneticField",
        "sensor_msgs/NavSatFix", "sensor_msgs/NavSatStatus", "imu_msgs/IMUmsg",
        "imu_interfaces/IMUmsg", "gps_msgs/GPSmsg", "gps_interfaces/GPSmsg",
        "custom_interfaces/Vectornav", "custom_msg/Customgps"}) {
    const MsgType* t = reg.Find(name);
    ASSERT_NE(t, nullptr) << name;
    EXPECT_FALSE(t->fields.empty()) << name;
  }
  // The GPS layout of the shrirag10 bag: 80 bytes a message.
  const MsgType* gps = reg.Find("gps_msgs/GPSmsg");
  ASSERT_NE(gps, nullptr);
  CdrWriter w;
  w.Header(1729636347, 354797253, "GPS1_Frame");
  w.F64(42.3369).F64(-71.0896).F64(18.6).F64(327345.3).F64(4689317.7).I32(19).Str("T");
  w.U8(0).U8(0);  // the writer's end padding
  ASSERT_EQ(w.bytes().size(), 80u);
  FlatMessage m;
  Status st = DecodeCdr(reg, *gps, w.bytes().data(), w.bytes().size(), &m);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(m.names.size(), 10u);
  EXPECT_EQ(m.names[3], "latitude");
  EXPECT_EQ(m.values[3].number, 42.3369);
  EXPECT_EQ(m.names[8], "zone");
  EXPECT_EQ(m.values[8].number, 19);
  EXPECT_EQ(m.values[9].text, "T");

  MsgRegistry ros1(RosDialect::kRos1);
  ros1.AddKnownTypes();
  const MsgType* h = ros1.Find("std_msgs/Header");
  ASSERT_NE(h, nullptr);
  ASSERT_EQ(h->fields.size(), 3u);
  EXPECT_EQ(h->fields[0].name, "seq");
}

}  // namespace
}  // namespace navfuse
