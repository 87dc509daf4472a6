// The command-line contract of DESIGN.md, checked on the real binary.
#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* cmd : {"info", "import", "record", "replay", "simulate", "calibrate", "filter",
                          "smooth", "compare", "send-calibration"}) {
    std::string out;
    EXPECT_EQ(RunCommand(NavfuseBinary() + " " + cmd + " --help", &out), 0) << cmd << out;
  }
}

TEST(Cli, MissingFileIsOneLineError) {
  std::string out;
  EXPECT_NE(RunCommand(NavfuseBinary() + " info /nonexistent/x.log", &out), 0);
  EXPECT_NE(out.find("/nonexistent/x.log"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

}  // namespace
}  // namespace navfuse::testing
