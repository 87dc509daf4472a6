// ROS 2 bags whose message types the bag does not describe: definitions from .msg files
// (--msg-path, a workspace above the bag), nested custom types, broken files, and the
// raw-sentence reading of a type with no definition at all.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/drive_builder.h"
#include "drivers/msg_files.h"
#include "drivers/raw_sentences.h"
#include "drivers/readers.h"
#include "tests/drivers/course_msg_bag.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

namespace fs = std::filesystem;
using testing::CdrWriter;
using testing::kCourseGpsCount;
using testing::kCourseImuCount;
using testing::McapWriter;
using testing::TempDir;
using testing::WriteCourseDb3;
using testing::WriteCourseMsgFiles;
using testing::WriteText;

struct Read {
  Status status;
  Drive drive;
};

Read ReadDb3(const fs::path& path, std::vector<std::string> msg_paths = {}) {
  Read r;
  ReadOptions options;
  options.msg_paths = std::move(msg_paths);
  DriveBuilder b(&r.drive);
  r.status = ReadRos2Sqlite(path.string(), options, &b);
  b.Finish();
  return r;
}

// A .db3 of one topic of `type` holding `count` messages: message i received at time_ns(i)
// with the bytes message(i).
template <typename Time, typename Message>
void WriteOneTopicDb3(const fs::path& bag, const std::string& type, int count, Time time_ns,
                      Message message) {
  fs::create_directories(bag.parent_path());
  testing::Db3Writer w(bag.string());
  w.Topic(1, "/topic", type);
  w.Exec("BEGIN");
  for (int i = 0; i < count; ++i) w.Message(1, time_ns(i), message(i));
  w.Exec("COMMIT");
}

// The notes that contain text.
std::vector<std::string> NotesWith(const Drive& d, const std::string& text) {
  std::vector<std::string> out;
  for (const std::string& n : d.notes)
    if (n.find(text) != std::string::npos) out.push_back(n);
  return out;
}

TEST(MsgFiles, MsgPathDefinesEveryCourseType) {
  TempDir dir;
  WriteCourseMsgFiles(dir.path() / "ws" / "src");
  for (bool with_gga : {false, true}) {
    SCOPED_TRACE(with_gga);
    const fs::path bag = dir.path() / "bags" / (with_gga ? "gga" : "plain") / "run_0.db3";
    WriteCourseDb3(bag, with_gga);
    Read r = ReadDb3(bag, {(dir.path() / "ws" / "src").string()});
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
    ASSERT_EQ(r.drive.gps.size(), size_t(kCourseGpsCount));
    // The raw sentence where there is one, else the decoded fields.
    EXPECT_NEAR(r.drive.gps[4].lat_deg, with_gga ? 42 + 23.4808 / 60 : 42.39134667 + 4e-5, 1e-7);
    EXPECT_NEAR(r.drive.gps[0].hdop, 1.25, 1e-9);
    EXPECT_NEAR(r.drive.imu[10].gyro_rad_s.z(), testing::kCourseGyroZ, 1e-9);
    EXPECT_EQ(NotesWith(r.drive, "definition from").size(), 2u)
        << ::testing::PrintToString(r.drive.notes);
    EXPECT_TRUE(NotesWith(r.drive, "has no definition").empty());
  }
}

TEST(MsgFiles, WorkspaceAboveTheBagIsFoundWithoutTheFlag) {
  TempDir dir;
  const fs::path ws = dir.path() / "ros2_ws";
  WriteCourseMsgFiles(ws / "src");
  const fs::path bag = ws / "data" / "drives" / "run" / "run_0.db3";
  WriteCourseDb3(bag, false);
  Read r = ReadDb3(bag);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
  EXPECT_EQ(r.drive.gps.size(), size_t(kCourseGpsCount));
  const std::vector<std::string> from = NotesWith(r.drive, "definition from");
  ASSERT_EQ(from.size(), 2u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NE(from[0].find((ws / "src" / "imu_msg" / "msg" / "IMUmsg.msg").string()),
            std::string::npos)
      << from[0];
}

// .msg files beside the bag (in its folder or a msg/ folder there) define types of any package.
TEST(MsgFiles, FilesBesideTheBag) {
  TempDir dir;
  const fs::path bag = dir.path() / "run" / "run_0.db3";
  WriteCourseDb3(bag, false);
  WriteText(dir.path() / "run" / "IMUmsg.msg", testing::kImuMsgText);
  WriteText(dir.path() / "msg" / "GpsMsg.msg", testing::kGpsMsgFields);
  Read r = ReadDb3(bag);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.gps.size(), size_t(kCourseGpsCount));
  EXPECT_EQ(NotesWith(r.drive, "definition from").size(), 2u);
}

TEST(MsgFiles, WithoutDefinitionsTheRawSentencesAreRead) {
  TempDir dir;
  const fs::path gga_bag = dir.path() / "gga" / "run_0.db3";
  WriteCourseDb3(gga_bag, true);
  Read r = ReadDb3(gga_bag);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
  ASSERT_EQ(r.drive.gps.size(), size_t(kCourseGpsCount));
  // The receive time is the bag's record time.
  EXPECT_NEAR(r.drive.imu[3].t_s, testing::CourseImuTimeNs(3) * 1e-9, 1e-6);
  const std::vector<std::string> imu_note = NotesWith(r.drive, "topic /imu: type");
  ASSERT_EQ(imu_note.size(), 1u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NE(imu_note[0].find("imu_msg/msg/IMUmsg has no definition (looked in: "),
            std::string::npos)
      << imu_note[0];
  EXPECT_NE(imu_note[0].find((dir.path() / "gga").string()), std::string::npos);
  EXPECT_NE(imu_note[0].find("read the $VNYMR string it carries"), std::string::npos);
  EXPECT_EQ(NotesWith(r.drive, "read the $GPGGA string it carries").size(), 1u);

  // Decoded fields only: nothing to find, the type is named as lacking.
  const fs::path plain_bag = dir.path() / "plain" / "run_0.db3";
  WriteCourseDb3(plain_bag, false);
  r = ReadDb3(plain_bag);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
  EXPECT_TRUE(r.drive.gps.empty());
  const std::vector<std::string> gps_note = NotesWith(r.drive, "topic /gps: type");
  ASSERT_EQ(gps_note.size(), 1u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NE(gps_note[0].find("gps_driver_msgs/msg/GpsMsg has no definition"), std::string::npos);
  EXPECT_NE(gps_note[0].find("skipped"), std::string::npos) << gps_note[0];
}

// A definition that does not match the recording (here the built-in imu_msgs/IMUmsg, raw last,
// against messages with raw second): the raw sentences are read, the first messages included.
TEST(MsgFiles, DefinitionThatDoesNotMatchFallsBackToTheRawSentences) {
  TempDir dir;
  const fs::path bag = dir.path() / "bag" / "bag_0.db3";
  WriteOneTopicDb3(bag, "imu_msgs/msg/IMUmsg", 30, testing::CourseImuTimeNs,
                   testing::CourseImuMessage);
  Read r = ReadDb3(bag);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 30u);
  EXPECT_TRUE(r.drive.rejects.empty());
  const std::vector<std::string> note = NotesWith(r.drive, "does not decode with its definition");
  ASSERT_EQ(note.size(), 1u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NE(note[0].find("read the $VNYMR string it carries"), std::string::npos) << note[0];
}

// Nothing readable: the error names each topic, its type and where definitions were looked for.
TEST(MsgFiles, BagOfOnlyUndescribedDecodedFieldsIsAnErrorNamingTheTypes) {
  TempDir dir;
  const fs::path bag = dir.path() / "gps" / "gps_0.db3";
  WriteOneTopicDb3(bag, "gps_driver_msgs/msg/GpsMsg", 3, testing::CourseGpsTimeNs,
                   [](int i) { return testing::CourseGpsMessage(i, false); });
  Read r = ReadDb3(bag);
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find(
                "skipped: /topic (gps_driver_msgs/msg/GpsMsg has no definition (looked in: " +
                bag.parent_path().string()),
            std::string::npos)
      << r.status.message();
}

// A custom type inside a custom type, across packages and by same-package short name; the raw
// string is empty, so the IMU numbers can only come from decoding.
TEST(MsgFiles, NestedCustomTypesAcrossPackages) {
  TempDir dir;
  const fs::path src = dir.path() / "defs";
  WriteCourseMsgFiles(src);
  WriteText(src / "car_msgs" / "msg" / "Sample.msg",
            "Header header\nimu_msg/IMUmsg vectornav\nQuality quality  # same package\n");
  WriteText(src / "car_msgs" / "msg" / "Quality.msg",
            "uint8 LEVEL_GOOD=2\nuint8 level\nvn_types/msg/Temperature temperature\n");
  WriteText(src / "vn_types" / "msg" / "Temperature.msg", "float32 celsius 21.5\n");
  const fs::path bag = dir.path() / "bag" / "bag_0.db3";
  WriteOneTopicDb3(bag, "car_msgs/msg/Sample", 10, testing::CourseImuTimeNs, [](int i) {
    CdrWriter m;
    testing::PutHeader(&m, testing::CourseImuTimeNs(i), "car");
    testing::PutHeader(&m, testing::CourseImuTimeNs(i), "imu");
    m.Str("");
    testing::PutImuAndMag(&m, testing::CourseImuTimeNs(i));
    m.U8(2).Put<float>(21.5f);
    return m.bytes();
  });
  Read r = ReadDb3(bag, {src.string()});
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.drive.imu.size(), 10u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NEAR(r.drive.imu[4].gyro_rad_s.z(), testing::kCourseGyroZ, 1e-9);
  EXPECT_TRUE(r.drive.rejects.empty());
}

TEST(MsgFiles, BrokenMsgFileIsAOneLineErrorNamingFileAndLine) {
  TempDir dir;
  const fs::path src = dir.path() / "ws" / "src";
  WriteCourseMsgFiles(src);
  const fs::path broken = src / "imu_msg" / "msg" / "IMUmsg.msg";
  WriteText(broken, "Header header\nstring raw\nfloat64\n");
  const fs::path bag = dir.path() / "ws" / "bags" / "run_0.db3";
  WriteCourseDb3(bag, true);
  Read r = ReadDb3(bag);
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message().find(broken.string() + " line 3"), std::string::npos)
      << r.status.message();
  EXPECT_EQ(r.status.message().find('\n'), std::string::npos);
}

// --msg-path first: its definition wins over a workspace's and over the built-in one.
TEST(MsgFiles, MsgPathComesBeforeTheWorkspaceAndTheBuiltIns) {
  TempDir dir;
  const fs::path ws = dir.path() / "ws";
  WriteText(ws / "src" / "imu_msgs" / "msg" / "IMUmsg.msg", "float64\n");  // would not parse
  WriteText(dir.path() / "mine" / "imu_msgs" / "msg" / "IMUmsg.msg", testing::kImuMsgText);
  const fs::path bag = ws / "bag" / "bag_0.db3";
  // Built in, with raw last: only the file's layout decodes these messages.
  WriteOneTopicDb3(bag, "imu_msgs/msg/IMUmsg", 5, testing::CourseImuTimeNs,
                   testing::CourseImuMessage);
  Read r = ReadDb3(bag, {(dir.path() / "mine").string()});
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), 5u);
  EXPECT_TRUE(r.drive.rejects.empty());
  const std::vector<std::string> from = NotesWith(r.drive, "definition from");
  ASSERT_EQ(from.size(), 1u) << ::testing::PrintToString(r.drive.notes);
  EXPECT_NE(from[0].find((dir.path() / "mine").string()), std::string::npos) << from[0];
  EXPECT_TRUE(NotesWith(r.drive, "does not decode").empty());
}

// An MCAP of the course types whose schemas hold imu_text and gps_text.
fs::path WriteCourseMcap(const fs::path& path, const std::string& imu_text,
                         const std::string& gps_text) {
  std::vector<uint8_t> records;
  auto add = [&records](const std::vector<uint8_t>& r) {
    records.insert(records.end(), r.begin(), r.end());
  };
  add(McapWriter::Schema(1, "imu_msg/msg/IMUmsg", imu_text));
  add(McapWriter::Schema(2, "gps_driver_msgs/msg/GpsMsg", gps_text));
  add(McapWriter::Channel(1, 1, "/imu"));
  add(McapWriter::Channel(2, 2, "/gps"));
  for (int i = 0; i < kCourseImuCount; ++i) {
    add(McapWriter::Message(1, i, testing::CourseImuTimeNs(i), testing::CourseImuMessage(i)));
    if (i % 40 == 0) {
      add(McapWriter::Message(2, i / 40, testing::CourseGpsTimeNs(i / 40),
                              testing::CourseGpsMessage(i / 40, false)));
    }
  }
  McapWriter writer;
  writer.Append(records);
  const std::vector<uint8_t> bytes = writer.Finish();
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return path;
}

Read ReadMcapWith(const fs::path& path, std::vector<std::string> msg_paths) {
  Read r;
  ReadOptions options;
  options.msg_paths = std::move(msg_paths);
  DriveBuilder b(&r.drive);
  r.status = ReadMcap(path.string(), options, &b);
  b.Finish();
  return r;
}

// An MCAP whose schemas hold no text: the .msg files, else the raw sentences.
TEST(MsgFiles, McapSchemasWithoutText) {
  TempDir dir;
  const fs::path src = dir.path() / "defs";
  WriteCourseMsgFiles(src);
  const fs::path path = WriteCourseMcap(dir.path() / "bag" / "bag_0.mcap", "", "");
  for (bool with_files : {true, false}) {
    SCOPED_TRACE(with_files);
    Read r = ReadMcapWith(
        path, with_files ? std::vector<std::string>{src.string()} : std::vector<std::string>{});
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
    EXPECT_EQ(r.drive.gps.size(), with_files ? size_t(kCourseGpsCount) : 0u);
    EXPECT_EQ(NotesWith(r.drive, "has no definition").size(), with_files ? 0u : 2u)
        << ::testing::PrintToString(r.drive.notes);
  }
}

// The definition the file stores comes before any .msg file, broken or not.
TEST(MsgFiles, McapSchemaComesBeforeTheFiles) {
  TempDir dir;
  const fs::path src = dir.path() / "defs";
  WriteText(src / "imu_msg" / "msg" / "IMUmsg.msg", "float64\n");
  WriteText(src / "gps_driver_msgs" / "msg" / "GpsMsg.msg", "float64\n");
  const fs::path path = WriteCourseMcap(dir.path() / "bag" / "bag_0.mcap", testing::kImuMsgText,
                                        testing::kGpsMsgFields);
  Read r = ReadMcapWith(path, {src.string()});
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
  EXPECT_EQ(r.drive.gps.size(), size_t(kCourseGpsCount));
  EXPECT_TRUE(NotesWith(r.drive, "definition from").empty());
}

// A schema that does not parse is named, and the raw sentences are still read.
TEST(MsgFiles, McapSchemaThatDoesNotParse) {
  TempDir dir;
  const fs::path path = WriteCourseMcap(dir.path() / "bag" / "bag_0.mcap", "float64\n", "");
  Read r = ReadMcapWith(path, {});
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_EQ(r.drive.imu.size(), size_t(kCourseImuCount));
  EXPECT_EQ(NotesWith(r.drive, "topic /imu: its schema does not parse").size(), 1u)
      << ::testing::PrintToString(r.drive.notes);
  EXPECT_EQ(NotesWith(r.drive, "read the $VNYMR string").size(), 1u);
}

TEST(MsgFiles, SearchedNamesEveryPlace) {
  TempDir dir;
  fs::create_directories(dir.path() / "ws" / "src");
  const MsgFiles files((dir.path() / "ws" / "run" / "run_0.db3").string(), {"/somewhere"});
  const std::string s = files.Searched();
  EXPECT_NE(s.find("--msg-path /somewhere"), std::string::npos) << s;
  EXPECT_NE(s.find((dir.path() / "ws" / "run").string()), std::string::npos) << s;
  EXPECT_NE(s.find((dir.path() / "ws" / "src").string()), std::string::npos) << s;
}

TEST(RawSentences, FindsTheSentencesInBytes) {
  CdrWriter w;
  w.Header(1, 2, "$GPXYZ,not,one").Str(testing::CourseVnymr(0)).F64(3.0);
  w.Str("$GNRMC,120510.000,A,4223.4808,N,07108.3354,W,0.0,0.0,191125,,,A*7F\r\n$GPGGA,1*00");
  const std::vector<std::string_view> found = FindRawSentences(w.bytes().data(), w.bytes().size());
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0], testing::CourseVnymr(0));
  EXPECT_EQ(found[1].substr(0, 6), "$GNRMC");
  EXPECT_EQ(found[1].back(), 'F');
  EXPECT_EQ(found[2], "$GPGGA,1*00");
  EXPECT_TRUE(FindRawSentences(nullptr, 0).empty());
  const uint8_t tail[] = {'x', '$', 'V', 'N'};
  EXPECT_TRUE(FindRawSentences(tail, sizeof tail).empty());
}

}  // namespace
}  // namespace navfuse
