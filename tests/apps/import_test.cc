// `navfuse import X -o a.log && navfuse info a.log` gives the counts of `navfuse info X`, and
// importing a.log again reproduces it byte for byte — for every format the real recordings
// come in (../shared/datasets; skipped where absent).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

nlohmann::json Info(const std::string& args) {
  std::string out;
  int rc = RunCommand(NavfuseBinary() + " info --json " + args + " 2>/dev/null", &out);
  EXPECT_EQ(rc, 0) << args << "\n" << out;
  if (rc != 0) return {};
  return nlohmann::json::parse(out);
}

struct Case {
  const char* name;
  std::vector<const char*> files;  // relative to ../shared/datasets
  size_t imu, gps;                 // counts navfuse must find
};

// Named in test output (GoogleTest would print the raw bytes of the struct).
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class ImportRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(ImportRoundTrip, SameCountsAndByteIdenticalReimport) {
  const Case& c = GetParam();
  std::string args;
  for (const char* f : c.files) {
    NAVFUSE_REQUIRE_DATASET(f);
    args += " '" + SharedDataset(f) + "'";
  }
  nlohmann::json direct = Info(args);
  ASSERT_FALSE(direct.is_null());
  EXPECT_EQ(direct["imu"]["count"].get<size_t>(), c.imu);
  EXPECT_EQ(direct["gps"]["count"].get<size_t>(), c.gps);
  TempDir dir;
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " import" + args + " -o " + dir.File("a.log"), &out), 0)
      << out;
  nlohmann::json via_log = Info(dir.File("a.log"));
  ASSERT_FALSE(via_log.is_null());
  EXPECT_EQ(via_log["imu"]["count"], direct["imu"]["count"]);
  EXPECT_EQ(via_log["gps"]["count"], direct["gps"]["count"]);
  EXPECT_EQ(via_log["rejected"]["count"], direct["rejected"]["count"]);
  EXPECT_EQ(via_log["gps"]["no_fix"], direct["gps"]["no_fix"]);
  ASSERT_EQ(
      RunCommand(NavfuseBinary() + " import " + dir.File("a.log") + " -o " + dir.File("b.log"),
                 &out),
      0)
      << out;
  EXPECT_TRUE(Slurp(dir.File("a.log")) == Slurp(dir.File("b.log")));
}

INSTANTIATE_TEST_SUITE_P(
    Datasets, ImportRoundTrip,
    ::testing::Values(
        Case{"freecode23_circle_csv",
             {"nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"},
             6001,
             147},
        Case{"freecode23_circle_bags",
             {"nu-s24-freecode23/circle/circle_imu.bag", "nu-s24-freecode23/circle/circle_gps.bag"},
             6001,
             147},
        Case{"freecode23_gga_text", {"nu-s24-freecode23/circle/circle_gps.txt"}, 0, 1380},
        Case{"freecode23_town_csv",
             {"nu-s24-freecode23/first_test/town_imu.csv",
              "nu-s24-freecode23/first_test/town_gps.csv"},
             26857,
             664},
        Case{"muhammadrafikh_bag",
             {"nu-f23-muhammadrafikh-circles/data_going_in_circles.bag"},
             5445,
             85},
        Case{"muhammadrafikh_csv",
             {"nu-f23-muhammadrafikh-circles/data_going_in_circles"},
             5445,
             85},
        Case{"shrirag10_db3", {"nu-f24-shrirag10/data_going_in_circles.bag"}, 5102, 128},
        Case{"shrirag10_mat", {"nu-f24-shrirag10/circles.mat"}, 5102, 128},
        Case{"rhoque_mcap", {"nu-f25-rhoque-circles/going_in_circles1"}, 2983, 74},
        Case{"rhoque_csv",
             {"nu-f25-rhoque-circles/imugoing_in_circles1.csv",
              "nu-f25-rhoque-circles/gpsgoing_in_circles1.csv"},
             3086,
             80},
        Case{"makiseyuki_mat",
             {"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"},
             50797,
             1270}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// shrirag10's GPS rows repeat each fix about 3.6 times: the log gets one GGA per fix, and says
// how many it left out.
TEST(Import, RepeatedGpsRowsWrittenOnce) {
  NAVFUSE_REQUIRE_DATASET("nu-f24-shrirag10/circles.mat");
  TempDir dir;
  std::string out;
  ASSERT_EQ(
      RunCommand(NavfuseBinary() + " import " + SharedDataset("nu-f24-shrirag10/circles.mat") +
                     " -o " + dir.File("a.log"),
                 &out),
      0)
      << out;
  EXPECT_NE(out.find("128 GPS fixes, 0 rejected; 332 repeated GPS lines"), std::string::npos)
      << out;
  const std::string log = Slurp(dir.File("a.log"));
  size_t gga = 0;
  for (size_t at = log.find(" gps $GPGGA"); at != std::string::npos;
       at = log.find(" gps $GPGGA", at + 1))
    ++gga;
  EXPECT_EQ(gga, 128u);
  EXPECT_NE(log.find("# note: 332 repeated GPS lines"), std::string::npos);
  nlohmann::json j = Info(dir.File("a.log"));
  EXPECT_EQ(j["gps"]["count"], 128);
  EXPECT_EQ(j["gps"]["duplicates_dropped"], 0);
}

// MATLAB table objects are read (drivers/mat_table); info says so in a note.
TEST(Info, TableObjectMatIsRead) {
  NAVFUSE_REQUIRE_DATASET("nu-f22-rahulkumar/imucircle1.mat");
  std::string out;
  EXPECT_EQ(
      RunCommand(NavfuseBinary() + " info " + SharedDataset("nu-f22-rahulkumar/imucircle1.mat"),
                 &out),
      0);
  EXPECT_NE(out.find("imucircle1.mat"), std::string::npos) << out;
  EXPECT_NE(out.find("imu: 5106 samples"), std::string::npos) << out;
  EXPECT_NE(out.find("MATLAB table of 5106 rows"), std::string::npos) << out;
}

TEST(Info, TeslaIsDetectedAndReported) {
  NAVFUSE_REQUIRE_DATASET("nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv");
  nlohmann::json j =
      Info(SharedDataset("nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv"));
  ASSERT_FALSE(j.is_null());
  // The raw sentence is preferred over the tesla columns, so the units are the sentence's.
  EXPECT_FALSE(j["imu"]["mag_units_found"].get<std::string>().empty());
  nlohmann::json mat = Info(SharedDataset("nu-f24-shrirag10/circles.mat"));
  ASSERT_FALSE(mat.is_null());
  EXPECT_NE(mat["imu"]["mag_units_found"].get<std::string>().find("tesla"), std::string::npos);
  double lo = mat["imu"]["mag_norm_gauss"][0], hi = mat["imu"]["mag_norm_gauss"][1];
  EXPECT_GT(lo, 0.05);
  EXPECT_LT(hi, 2.0);
}

}  // namespace
}  // namespace navfuse::testing
