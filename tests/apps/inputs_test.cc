// Inputs that hold several recordings, on the real binary: the jobs refuse them with the command
// for each recording; info lists them (text and JSON).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

TEST(Inputs, CompareOnAFolderOfThreeRecordingsRefusesWithTheCommandForEach) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23");
  const std::string dir = SharedDataset("nu-s24-freecode23");
  TempDir out;
  std::string text;
  EXPECT_EQ(RunCommand(NavfuseBinary() + " compare " + dir + " -o " + out.File("x"), &text), 1)
      << text;
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "navfuse: " + dir + " holds 3 recordings that do not overlap in time; give one:");
  EXPECT_NE(text.find("navfuse compare " + dir + "/first_test/town_gps.bag " + dir +
                      "/first_test/town_imu.csv -o " + out.File("x")),
            std::string::npos)
      << text;
  EXPECT_FALSE(std::filesystem::exists(out.File("x/summary.json")));
}

TEST(Inputs, InfoListsTheRecordingsOfAFolder) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23");
  const std::string dir = SharedDataset("nu-s24-freecode23");
  std::string text;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " info --json " + dir, &text), 0);
  const nlohmann::json j = nlohmann::json::parse(text);
  ASSERT_EQ(j["recordings"].size(), 3u);
  EXPECT_EQ(j["recordings"][2]["gps_count"], 671);
  EXPECT_EQ(j["recordings"][1]["info"]["imu"]["count"], 26857);
  EXPECT_EQ(j["imu"]["count"], 6001);  // the keys of a file: the first recording's
  text.clear();
  ASSERT_EQ(RunCommand(NavfuseBinary() + " info " + dir + "/circle", &text), 0);
  EXPECT_EQ(text.rfind(dir + "/circle holds 1 recording:", 0), 0u) << text;
  EXPECT_NE(text.find("imu: 6001 samples, 40.00 Hz (median interval 0.0250 s)"), std::string::npos)
      << text;
}

}  // namespace
}  // namespace navfuse::testing
