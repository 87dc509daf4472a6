#include "drivers/ros_message.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace navfuse {
namespace {

using ::testing::HasSubstr;

// Little-endian ROS 1 serialization helpers.
struct Bytes {
  std::vector<uint8_t> b;
  template <typename T>
  Bytes& Put(T v) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
    return *this;
  }
  Bytes& Str(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
};

constexpr char kHeaderDef[] =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# sequence ID\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";

std::string CustomDefinition() {
  return std::string(
             "# A custom VN-100 message, as a lab driver might define it\n"
             "uint8 MODE_A=1   # a constant, skipped\n"
             "string GREETING=hello # another\n"
             "Header header\n"
             "float64[3] gyro   # rad/s\n"
             "Sample[] samples\n"
             "uint8[] blob\n"
             "char[4] tag\n"
             "duration dt\n"
             "string raw\n") +
         kHeaderDef +
         "================================================================================\n"
         "MSG: test_driver/Sample\n"
         "int16 a\n"
         "bool ok\n";
}

TEST(MsgRegistryTest, ParsesFieldsArraysConstantsAndSections) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("test_driver/Vn", CustomDefinition()).ok());
  const MsgType* t = reg.Find("test_driver/Vn");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->fields.size(), 7u);  // constants left out
  EXPECT_EQ(t->fields[0].type, "Header");
  EXPECT_EQ(t->fields[0].name, "header");
  EXPECT_EQ(t->fields[1].type, "float64");
  EXPECT_EQ(t->fields[1].array, MsgField::Array::kFixed);
  EXPECT_EQ(t->fields[1].fixed_size, 3u);
  EXPECT_EQ(t->fields[2].type, "Sample");
  EXPECT_EQ(t->fields[2].array, MsgField::Array::kDynamic);
  EXPECT_EQ(t->fields[4].fixed_size, 4u);
  EXPECT_EQ(t->fields[6].name, "raw");

  // "Header" means std_msgs/Header; a bare name resolves in the package that uses it.
  const MsgType* header = reg.Find("Header", "test_driver");
  ASSERT_NE(header, nullptr);
  EXPECT_EQ(header->full_name, "std_msgs/Header");
  ASSERT_EQ(header->fields.size(), 3u);
  EXPECT_EQ(header->fields[1].type, "time");
  const MsgType* sample = reg.Find("Sample", "test_driver");
  ASSERT_NE(sample, nullptr);
  EXPECT_EQ(sample->full_name, "test_driver/Sample");
  EXPECT_EQ(reg.Find("Sample", "other_pkg"), sample);  // unique short name
  EXPECT_EQ(reg.Find("Nothing", "test_driver"), nullptr);
  EXPECT_EQ(reg.Find("float64"), nullptr);
}

TEST(MsgRegistryTest, ParsesRos2Syntax) {
  MsgRegistry reg(RosDialect::kRos2);
  const std::string def =
      "std_msgs/msg/Header header\n"
      "float64 x 0.0          # default value\n"
      "string<=8 name \"abc\"\n"
      "float64[<=3] bounded\n"
      "int32[] values [1, 2]\n"
      "int32 LIMIT=5\n"
      "================================================================================\n"
      "MSG: std_msgs/msg/Header\n"
      "builtin_interfaces/Time stamp\n"
      "string frame_id\n"
      "================================================================================\n"
      "MSG: builtin_interfaces/Time\n"
      "int32 sec\n"
      "uint32 nanosec\n";
  ASSERT_TRUE(reg.AddDefinition("my_pkg/msg/Fix", def).ok());
  const MsgType* t = reg.Find("my_pkg/msg/Fix");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->full_name, "my_pkg/Fix");
  ASSERT_EQ(t->fields.size(), 5u);
  EXPECT_EQ(t->fields[0].type, "std_msgs/Header");
  EXPECT_EQ(t->fields[1].name, "x");
  EXPECT_EQ(t->fields[1].array, MsgField::Array::kNone);
  EXPECT_EQ(t->fields[2].type, "string");
  EXPECT_EQ(t->fields[2].name, "name");
  EXPECT_EQ(t->fields[3].array, MsgField::Array::kDynamic);
  EXPECT_EQ(t->fields[4].array, MsgField::Array::kDynamic);
  ASSERT_NE(reg.Find("std_msgs/Header"), nullptr);
  EXPECT_EQ(reg.Find("builtin_interfaces/msg/Time")->fields[1].name, "nanosec");
}

TEST(MsgRegistryTest, RejectsMalformedDefinitions) {
  MsgRegistry reg(RosDialect::kRos1);
  Status s = reg.AddDefinition("a/B", "float64 x\n=====\nfloat64 y\n");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("MSG:"));
  EXPECT_FALSE(reg.AddDefinition("a/B", "float64[x] v\n").ok());
  EXPECT_FALSE(reg.AddDefinition("a/B", "float64[3 v\n").ok());
  EXPECT_FALSE(reg.AddDefinition("a/B", "float64\n").ok());
  EXPECT_FALSE(reg.AddDefinition("a/B", "float64 x\n====\n").ok());
  EXPECT_FALSE(reg.AddDefinition("", "float64 x\n").ok());
  EXPECT_EQ(reg.Find("a/B"), nullptr);  // nothing half-added
}

TEST(MsgRegistryTest, LaterDefinitionReplacesEarlier) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("a/B", "float64 x\n").ok());
  ASSERT_TRUE(reg.AddDefinition("a/B", "float64 x\nfloat64 y\n").ok());
  EXPECT_EQ(reg.Find("a/B")->fields.size(), 2u);
}

Bytes CustomMessage() {
  Bytes m;
  m.Put<uint32_t>(7).Put<uint32_t>(1711303183).Put<uint32_t>(227356195).Str("imu1_frame");
  m.Put<double>(0.1).Put<double>(-0.2).Put<double>(0.3);
  m.Put<uint32_t>(2).Put<int16_t>(-5).Put<uint8_t>(1).Put<int16_t>(300).Put<uint8_t>(0);
  m.Put<uint32_t>(3).Put<uint8_t>('a').Put<uint8_t>('b').Put<uint8_t>('c');
  m.Put<uint8_t>('V').Put<uint8_t>('N').Put<uint8_t>('1').Put<uint8_t>('0');
  m.Put<int32_t>(-2).Put<int32_t>(-500);
  m.Str("$VNYMR,1*00");
  return m;
}

TEST(DecodeRos1Test, FlattensNestedArraysTimesAndText) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("test_driver/Vn", CustomDefinition()).ok());
  Bytes m = CustomMessage();
  FlatMessage flat;
  Status s = DecodeRos1(reg, *reg.Find("test_driver/Vn"), m.b.data(), m.b.size(), &flat);
  ASSERT_TRUE(s.ok()) << s.message();
  const std::vector<std::string> names = {"header.seq",
                                          "header.stamp.secs",
                                          "header.stamp.nsecs",
                                          "header.frame_id",
                                          "gyro[0]",
                                          "gyro[1]",
                                          "gyro[2]",
                                          "samples[0].a",
                                          "samples[0].ok",
                                          "samples[1].a",
                                          "samples[1].ok",
                                          "blob",
                                          "tag",
                                          "dt.secs",
                                          "dt.nsecs",
                                          "raw"};
  ASSERT_EQ(flat.names, names);
  ASSERT_EQ(flat.values.size(), names.size());
  EXPECT_EQ(flat.values[0].number, 7);
  EXPECT_EQ(flat.values[1].number, 1711303183);
  EXPECT_EQ(flat.values[2].number, 227356195);
  EXPECT_TRUE(flat.values[3].is_text);
  EXPECT_EQ(flat.values[3].text, "imu1_frame");
  EXPECT_EQ(flat.values[5].number, -0.2);
  EXPECT_EQ(flat.values[7].number, -5);
  EXPECT_EQ(flat.values[8].number, 1);
  EXPECT_EQ(flat.values[9].number, 300);
  EXPECT_EQ(flat.values[10].number, 0);
  EXPECT_TRUE(flat.values[11].is_text);
  EXPECT_EQ(flat.values[11].text, "abc");
  EXPECT_EQ(flat.values[12].text, "VN10");
  EXPECT_EQ(flat.values[13].number, -2);
  EXPECT_EQ(flat.values[14].number, -500);
  EXPECT_FALSE(flat.values[0].is_text);
  EXPECT_TRUE(flat.values[15].is_text);
  EXPECT_EQ(flat.values[15].text, "$VNYMR,1*00");
}

TEST(DecodeRos1Test, EveryTruncationIsAnErrorNeverAnOverread) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("test_driver/Vn", CustomDefinition()).ok());
  const MsgType& type = *reg.Find("test_driver/Vn");
  Bytes m = CustomMessage();
  for (size_t n = 0; n < m.b.size(); ++n) {
    // A copy of exactly n bytes, so that a sanitizer build catches any read past it.
    std::vector<uint8_t> cut(m.b.begin(), m.b.begin() + static_cast<long>(n));
    FlatMessage flat;
    Status s = DecodeRos1(reg, type, cut.data(), cut.size(), &flat);
    EXPECT_FALSE(s.ok()) << "prefix of " << n << " bytes decoded";
  }
  // Longer than the definition says: also a mismatch.
  m.Put<uint8_t>(0);
  FlatMessage flat;
  Status s = DecodeRos1(reg, type, m.b.data(), m.b.size(), &flat);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("left over"));
}

TEST(DecodeRos1Test, CorruptCountsAndLengthsFailFast) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("a/Arr", "float64[] v\nstring s\n").ok());
  const MsgType& type = *reg.Find("a/Arr");
  Bytes m;
  m.Put<uint32_t>(0xFFFFFFF0u).Put<double>(1.0);
  FlatMessage flat;
  Status s = DecodeRos1(reg, type, m.b.data(), m.b.size(), &flat);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("truncated"));

  Bytes m2;
  m2.Put<uint32_t>(1).Put<double>(2.5).Put<uint32_t>(0x7FFFFFFFu).Put<uint8_t>('x');
  s = DecodeRos1(reg, type, m2.b.data(), m2.b.size(), &flat);
  EXPECT_FALSE(s.ok());

  // Arrays of empty messages take no bytes per element: the count is bounded another way.
  ASSERT_TRUE(reg.AddDefinition("a/Empties", "Empty[] e\n=====\nMSG: a/Empty\n").ok());
  Bytes m3;
  m3.Put<uint32_t>(0xFFFFFFFFu);
  s = DecodeRos1(reg, *reg.Find("a/Empties"), m3.b.data(), m3.b.size(), &flat);
  EXPECT_FALSE(s.ok());
}

TEST(DecodeRos1Test, UnknownAndSelfReferentialTypesAreErrors) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("a/B", "Missing m\n").ok());
  Bytes m;
  m.Put<uint32_t>(0);
  FlatMessage flat;
  Status s = DecodeRos1(reg, *reg.Find("a/B"), m.b.data(), m.b.size(), &flat);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("Missing"));

  ASSERT_TRUE(reg.AddDefinition("a/Loop", "float64 x\nLoop next\n").ok());
  std::vector<uint8_t> zeros(4096, 0);
  s = DecodeRos1(reg, *reg.Find("a/Loop"), zeros.data(), zeros.size(), &flat);
  EXPECT_FALSE(s.ok());
}

TEST(DecodeRos1Test, EmptyMessageAndPrimitives) {
  MsgRegistry reg(RosDialect::kRos1);
  ASSERT_TRUE(reg.AddDefinition("a/P",
                                "int8 a\nuint16 b\nint32 c\nuint64 d\nint64 e\nfloat32 f\n"
                                "byte g\nchar h\nstring[] names\n")
                  .ok());
  Bytes m;
  m.Put<int8_t>(-3).Put<uint16_t>(65535).Put<int32_t>(-70000).Put<uint64_t>(1ull << 40);
  m.Put<int64_t>(-(1ll << 33)).Put<float>(0.5f).Put<int8_t>(-1).Put<uint8_t>(200);
  m.Put<uint32_t>(2).Str("x").Str("");
  FlatMessage flat;
  Status s = DecodeRos1(reg, *reg.Find("a/P"), m.b.data(), m.b.size(), &flat);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(flat.values.size(), 10u);
  EXPECT_EQ(flat.values[0].number, -3);
  EXPECT_EQ(flat.values[1].number, 65535);
  EXPECT_EQ(flat.values[2].number, -70000);
  EXPECT_EQ(flat.values[3].number, 1099511627776.0);
  EXPECT_EQ(flat.values[4].number, -8589934592.0);
  EXPECT_EQ(flat.values[5].number, 0.5);
  EXPECT_EQ(flat.values[6].number, -1);
  EXPECT_EQ(flat.values[7].number, 200);
  EXPECT_EQ(flat.names[8], "names[0]");
  EXPECT_EQ(flat.values[8].text, "x");
  EXPECT_TRUE(flat.values[9].is_text);

  ASSERT_TRUE(reg.AddDefinition("a/Nothing", "# only a comment\n").ok());
  s = DecodeRos1(reg, *reg.Find("a/Nothing"), nullptr, 0, &flat);
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(flat.names.empty());
}

}  // namespace
}  // namespace navfuse
