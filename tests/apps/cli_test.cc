// The command-line contract of DESIGN.md, checked on the real binary.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

// RunCommand with *out holding this command's output only.
int RunFresh(const std::string& command, std::string* out) {
  out->clear();
  return RunCommand(command, out);
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* cmd : {"info", "import", "record", "replay", "simulate", "calibrate", "filter",
                          "smooth", "compare", "send-calibration"}) {
    std::string out;
    EXPECT_EQ(RunFresh(NavfuseBinary() + " " + cmd + " --help", &out), 0) << cmd << out;
  }
}

TEST(Cli, MissingFileIsOneLineError) {
  std::string out;
  EXPECT_NE(RunFresh(NavfuseBinary() + " info /nonexistent/x.log", &out), 0);
  EXPECT_NE(out.find("/nonexistent/x.log"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(Cli, UnknownCommandNamesTheCommands) {
  std::string out;
  EXPECT_EQ(RunFresh(NavfuseBinary() + " foo bar.log", &out), 2);
  EXPECT_EQ(out.rfind("navfuse: unknown command 'foo'; commands: info, import, record,", 0), 0u)
      << out;
  EXPECT_NE(out.find("send-calibration"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(RunFresh(NavfuseBinary(), &out), 2);
  EXPECT_EQ(out.rfind("navfuse: no command given; commands: info, import,", 0), 0u) << out;
  EXPECT_EQ(RunFresh(NavfuseBinary() + " --version", &out), 0) << out;
}

// Lines of datasets/default/drive.log whose stream is `stream` (its header kept).
std::string OneStream(const std::string& stream, const TempDir& dir) {
  std::ifstream in(SourcePath("datasets/default/drive.log"));
  const std::string path = dir.File(stream + "_only.log");
  std::ofstream out(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("#", 0) == 0 || line.find(" " + stream + " $") != std::string::npos)
      out << line << "\n";
  return path;
}

// An IMU-only or GPS-only recording: the jobs that need both refuse it in one line naming the
// file, what it holds and what works instead; nothing prints NaN.
TEST(Cli, OneStreamRecordingsAreRefusedByTheJobsThatNeedBoth) {
  TempDir dir;
  const std::string imu = OneStream("imu", dir), gps = OneStream("gps", dir);
  for (const char* cmd : {"filter", "smooth", "compare"}) {
    std::string out;
    EXPECT_EQ(RunFresh(NavfuseBinary() + " " + cmd + " " + imu + " -o " + dir.File("o"), &out), 1);
    EXPECT_EQ(out, "navfuse: " + imu + ": no GPS fixes (24000 IMU samples); " + cmd +
                       " needs both IMU and GPS: give the GPS recording too (calibrate works on "
                       "the IMU alone)\n");
    EXPECT_EQ(RunFresh(NavfuseBinary() + " " + cmd + " " + gps + " -o " + dir.File("o"), &out), 1);
    EXPECT_NE(out.find(gps + ": no IMU data (562 GPS fixes); " + std::string(cmd) +
                       " needs both IMU and GPS"),
              std::string::npos)
        << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
  std::string out;
  EXPECT_EQ(RunFresh(NavfuseBinary() + " calibrate " + gps + " -o " + dir.File("o"), &out), 1);
  EXPECT_NE(out.find(gps + ": no IMU data (562 GPS fixes); calibrate needs"), std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir.File("o")));
  // calibrate works on the IMU alone, and says nothing that is not a number.
  ASSERT_EQ(RunFresh(NavfuseBinary() + " calibrate " + imu + " -o " + dir.File("cal"), &out), 0)
      << out;
  for (const std::string& text :
       {out, Slurp(dir.File("cal/summary.json")), Slurp(dir.File("cal/calibration.json"))}) {
    EXPECT_EQ(text.find("nan"), std::string::npos) << text.substr(0, 2000);
    EXPECT_EQ(text.find("NaN"), std::string::npos) << text.substr(0, 2000);
  }
  for (const std::string& f : {imu, gps}) {
    ASSERT_EQ(RunFresh(NavfuseBinary() + " info " + f, &out), 0) << out;
    EXPECT_EQ(out.find("nan"), std::string::npos) << out;
  }
}

// --calibration with a file that is no calibration: one printable line naming it and the
// formats accepted, before any recording is read.
TEST(Cli, CalibrationThatIsAnImageIsOneCleanLine) {
  TempDir dir;
  std::ofstream(dir.File("pic.png"), std::ios::binary)
      << std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff", 16);
  std::string out;
  EXPECT_EQ(RunFresh(NavfuseBinary() + " filter " + SourcePath("datasets/default/drive.log") +
                         " --calibration " + dir.File("pic.png") + " -o " + dir.File("o"),
                     &out),
            1);
  EXPECT_EQ(out.rfind("navfuse: " + dir.File("pic.png") + ": not a calibration file", 0), 0u)
      << out;
  EXPECT_NE(out.find("vn100_mag_compensation.txt"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  for (char ch : out) EXPECT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7f)) << static_cast<int>(ch);
}

}  // namespace
}  // namespace navfuse::testing
