// The calibration verdict end to end on the real binary: calibrate grades the circles, writes
// the grade into calibration.json, summary.json and every export, and sending refuses a poor
// one unless --force (through the pseudo-terminal of `navfuse replay`, as send-calibration's
// own test does).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

const char* const kExports[] = {"calibration.yaml", "vn100_mag_compensation.txt", "ardupilot.param",
                                "px4.params", "magcal.m"};

nlohmann::json Json(const std::string& path) {
  return nlohmann::json::parse(Slurp(path), nullptr, false);
}

// Runs calibrate on inputs into dir; the terminal text into *out.
void Calibrate(const std::string& inputs, const std::string& dir, std::string* out) {
  ASSERT_EQ(RunCommand(NavfuseBinary() + " calibrate " + inputs + " -o " + dir, out), 0) << *out;
}

// calibration.json, summary.json and the terminal agree on the grade; every export states it
// in a comment and says b_z is assumed next to its z value.
void ExpectGradeEverywhere(const std::string& dir, const std::string& out,
                           const std::string& grade) {
  const nlohmann::json cal = Json(dir + "/calibration.json");
  const nlohmann::json sum = Json(dir + "/summary.json");
  ASSERT_TRUE(cal.contains("verdict")) << cal.dump();
  EXPECT_EQ(cal["verdict"]["grade"], grade) << cal["verdict"].dump(1);
  EXPECT_EQ(sum["calibration_verdict"], cal["verdict"]);
  EXPECT_EQ(cal["verdict"]["checks"].size(), 5u);
  EXPECT_TRUE(sum["options"]["verdict"].contains("good_turns"));  // calibrate: options are its own
  const std::string summary = cal["verdict"]["summary"];
  EXPECT_NE(out.find("verdict: " + summary + "\n"), std::string::npos) << out;
  EXPECT_NE(out.find("\nverdict: "), std::string::npos) << out;
  for (const char* name : kExports) {
    const std::string text = Slurp(dir + "/" + name);
    EXPECT_NE(text.find("calibration verdict: " + summary), std::string::npos) << name;
    EXPECT_NE(text.find("from an assumed dip of "), std::string::npos) << name;
  }
  EXPECT_NE(Slurp(dir + "/ardupilot.param").find("# COMPASS_OFS_Z from an assumed dip of"),
            std::string::npos);
  EXPECT_NE(Slurp(dir + "/px4.params").find("# CAL_MAG0_ZOFF from an assumed dip of"),
            std::string::npos);
  EXPECT_NE(cal.value("b_z_note", "").find("not measured"), std::string::npos) << cal.dump();
}

TEST(CalibrationVerdictEndToEnd, SimulatedDefaultDriveIsGood) {
  TempDir dir;
  std::string out;
  Calibrate(SourcePath("datasets/default/drive.log"), dir.File("cal"), &out);
  ExpectGradeEverywhere(dir.File("cal"), out, "good");
}

TEST(CalibrationVerdictEndToEnd, ThresholdsAreOptions) {
  TempDir dir;
  std::string out;
  Calibrate(SourcePath("datasets/default/drive.log") + " --good-turns 6", dir.File("cal"), &out);
  ExpectGradeEverywhere(dir.File("cal"), out, "marginal");
  EXPECT_EQ(Json(dir.File("cal") + "/summary.json")["options"]["verdict"]["good_turns"], 6.0);
  EXPECT_NE(out.find("turns covered (good from 6,"), std::string::npos) << out;
}

TEST(CalibrationVerdictEndToEnd, MuhammadrafikhCirclesArePoorAndNotSent) {
  const std::string rel = "nu-f23-muhammadrafikh-circles/data_going_in_circles.bag";
  NAVFUSE_REQUIRE_DATASET(rel);
  TempDir dir;
  std::string out;
  Calibrate(SharedDataset(rel), dir.File("cal"), &out);
  ExpectGradeEverywhere(dir.File("cal"), out, "poor");
  EXPECT_NE(out.find("verdict: poor: the fit residual is 17."), std::string::npos) << out;
  // Refused before the port is opened: the message is the verdict's, not the port's.
  std::string sent;
  EXPECT_NE(RunCommand(NavfuseBinary() + " calibrate " + SharedDataset(rel) + " -o " +
                           dir.File("cal2") + " --send-to /nonexistent/tty",
                       &sent),
            0);
  const std::string last = sent.substr(sent.rfind('\n', sent.size() - 2) + 1);
  EXPECT_NE(last.find("verdict is poor"), std::string::npos) << sent;
  EXPECT_NE(last.find("--force"), std::string::npos) << sent;
  EXPECT_NE(last.find(dir.File("cal2") + "/calibration.json"), std::string::npos) << sent;
}

TEST(CalibrationVerdictEndToEnd, MakiseyukiIsMarginal) {
  NAVFUSE_REQUIRE_DATASET("nu-s19-makiseyuki/testdrive_imu.mat");
  TempDir dir;
  std::string out;
  Calibrate(SharedDataset("nu-s19-makiseyuki"), dir.File("cal"), &out);
  ExpectGradeEverywhere(dir.File("cal"), out, "marginal");
}

// Rewrites the grade of a calibrate output folder to poor (calibration.json, summary.json and
// the VN-100 script), so a good recording tests the refusal.
void MarkPoor(const std::string& dir) {
  nlohmann::json cal = Json(dir + "/calibration.json");
  cal["verdict"]["grade"] = "poor";
  cal["verdict"]["summary"] = "poor: made poor by the test";
  std::ofstream(dir + "/calibration.json") << cal.dump();
  std::string script = Slurp(dir + "/vn100_mag_compensation.txt");
  const size_t at = script.find("calibration verdict: good");
  ASSERT_NE(at, std::string::npos) << script;
  script.replace(at, std::string("calibration verdict: good").size(), "calibration verdict: poor");
  std::ofstream(dir + "/vn100_mag_compensation.txt") << script;
}

TEST(CalibrationVerdictEndToEnd, SendRefusesAPoorCalibrationUnlessForced) {
  TempDir dir;
  const std::string cal = dir.File("cal");
  std::string out;
  Calibrate(SourcePath("datasets/default/drive.log"), cal, &out);
  MarkPoor(cal);
  const std::string imu = dir.File("imu"), gps = dir.File("gps");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string bin = NavfuseBinary(), log = dir.File("replay.log");
    const std::string drive = SourcePath("datasets/default/drive.log");
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) dup2(fileno(f), 1), dup2(fileno(f), 2);
    execl(bin.c_str(), bin.c_str(), "replay", drive.c_str(), "--imu-link", imu.c_str(),
          "--gps-link", gps.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !std::filesystem::exists(imu); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(imu)) << Slurp(dir.File("replay.log"));
  const std::string send = NavfuseBinary() + " send-calibration ";
  std::string refused_json, refused_txt, forced;
  const int rc_json = RunCommand(send + cal + "/calibration.json --imu " + imu, &refused_json);
  const int rc_txt =
      RunCommand(send + cal + "/vn100_mag_compensation.txt --imu " + imu, &refused_txt);
  const int rc_forced =
      RunCommand(send + cal + "/calibration.json --force --no-save --imu " + imu, &forced);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(rc_json, 1) << refused_json;
  EXPECT_EQ(std::count(refused_json.begin(), refused_json.end(), '\n'), 1) << refused_json;
  EXPECT_NE(refused_json.find("poor: made poor by the test; not sent"), std::string::npos)
      << refused_json;
  EXPECT_EQ(refused_json.find("sent and confirmed"), std::string::npos) << refused_json;
  EXPECT_EQ(rc_txt, 1) << refused_txt;
  EXPECT_NE(refused_txt.find("--force"), std::string::npos) << refused_txt;
  EXPECT_EQ(rc_forced, 0) << forced;
  EXPECT_NE(forced.find("sent and confirmed: $VNWRG,23,"), std::string::npos) << forced;
}

}  // namespace
}  // namespace navfuse::testing
