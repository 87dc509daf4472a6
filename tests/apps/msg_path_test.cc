// `navfuse info` on a ROS 2 bag of custom message types, on the real binary: with --msg-path it
// reads every message; without, it names each type it lacked and where it looked.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/drivers/course_msg_bag.h"
#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

TEST(MsgPath, InfoReadsEveryMessageWithTheDefinitionsAndNamesWhatItLackedWithout) {
  TempDir dir;
  const std::filesystem::path src = dir.path() / "ws" / "src";
  WriteCourseMsgFiles(src);
  const std::filesystem::path bag = dir.path() / "bags" / "run" / "run_0.db3";
  WriteCourseDb3(bag, false);
  std::string text;
  ASSERT_EQ(
      RunCommand(NavfuseBinary() + " info --json " + bag.string() + " --msg-path " + src.string(),
                 &text),
      0)
      << text;
  nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["imu"]["count"], kCourseImuCount);
  EXPECT_EQ(j["gps"]["count"], kCourseGpsCount);

  text.clear();
  ASSERT_EQ(RunCommand(NavfuseBinary() + " info " + bag.string(), &text), 0) << text;
  for (const char* type : {"imu_msg/msg/IMUmsg", "gps_driver_msgs/msg/GpsMsg"}) {
    const size_t at = text.find(std::string("type ") + type + " has no definition (looked in: ");
    ASSERT_NE(at, std::string::npos) << type << "\n" << text;
    const std::string line = text.substr(at, text.find('\n', at) - at);
    EXPECT_NE(line.find((dir.path() / "bags" / "run").string()), std::string::npos) << line;
  }
  EXPECT_NE(text.find("read the $VNYMR string it carries"), std::string::npos) << text;

  text.clear();
  EXPECT_NE(
      RunCommand(NavfuseBinary() + " info " + bag.string() + " --msg-path " + dir.File("absent"),
                 &text),
      0);
}

}  // namespace
}  // namespace navfuse::testing
