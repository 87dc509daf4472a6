// calibrate, filter, smooth, compare and send-calibration end to end on the real binary: every
// file each promises (estimator/pipeline.h), the same numbers in the terminal, summary.json and
// the report, and the report as a browser shows it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

// One simulated drive (circles first, then town) shared by the tests: 300 s keeps the
// smoother's two solves to a few seconds.
class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    std::string out;
    const int rc = RunCommand(NavfuseBinary() + " simulate -o " + Drive() + " --truth " +
                                  dir_->File("truth.json") + " --seed 11 --duration 300",
                              &out);
    ASSERT_EQ(rc, 0) << out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Drive() { return dir_->File("drive.log"); }
  static std::string Out(const std::string& name) { return dir_->File(name); }
  static nlohmann::json Json(const std::string& path) {
    return nlohmann::json::parse(Slurp(path), nullptr, false);
  }
  static TempDir* dir_;
};
TempDir* PipelineTest::dir_ = nullptr;

void ExpectFiles(const std::string& dir, const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    const std::string p = dir + "/" + n;
    EXPECT_TRUE(std::filesystem::exists(p)) << p;
    if (std::filesystem::exists(p)) {
      EXPECT_GT(std::filesystem::file_size(p), 50u) << p;
    }
  }
}

std::string LastLine(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

// summary.json solver.steps: every step named, in order, with a time; the top-level steps
// (no dot) add up to less than the process took.
void ExpectStepTimes(const nlohmann::json& steps, const std::vector<std::string>& expected,
                     double process_s) {
  ASSERT_TRUE(steps.is_array()) << steps.dump();
  std::vector<std::string> names;
  double top = 0;
  for (const auto& st : steps) {
    names.push_back(st["step"]);
    const double s = st["seconds"].get<double>();
    EXPECT_GE(s, 0.0) << st.dump();
    if (names.back().find('.') == std::string::npos) top += s;
  }
  size_t at = 0;
  for (const std::string& e : expected) {
    const auto it = std::find(names.begin() + at, names.end(), e);
    EXPECT_NE(it, names.end()) << e << " missing or out of order in " << steps.dump();
    if (it != names.end()) at = it - names.begin();
  }
  EXPECT_GT(top, 0.0);
  EXPECT_LE(top, process_s);
}

TEST_F(PipelineTest, CalibrateWritesEveryExportAndAReport) {
  const std::string out_dir = Out("cal");
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " calibrate " + Drive() + " -o " + out_dir, &out), 0)
      << out;
  ExpectFiles(out_dir,
              {"calibration.json", "calibration.yaml", "vn100_mag_compensation.txt",
               "ardupilot.param", "px4.params", "magcal.m", "summary.json", "report.html"});
  EXPECT_EQ(LastLine(out), "report: " + out_dir + "/report.html");
  const nlohmann::json s = Json(out_dir + "/summary.json");
  const nlohmann::json truth = Json(Out("truth.json"));
  ASSERT_TRUE(s.contains("calibration")) << out;
  EXPECT_EQ(s["command"], "calibrate");
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(s["calibration"]["hard_iron_gauss"][i].get<double>(),
                truth["calibration"]["hard_iron_gauss"][i].get<double>(), 0.03);
  const std::string html = Slurp(out_dir + "/report.html");
  EXPECT_NE(html.find("<svg id=\"fig-mag-xy\""), std::string::npos);
  EXPECT_NE(html.find("<svg id=\"fig-mag-time\""), std::string::npos);
}

TEST_F(PipelineTest, FilterWritesTracksCsvsAndAReport) {
  const std::string out_dir = Out("filter");
  std::string out;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(RunCommand(NavfuseBinary() + " filter " + Drive() + " -o " + out_dir, &out), 0) << out;
  const double process_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectFiles(out_dir,
              {"trajectory.csv", "headings.csv", "velocity.csv", "lateral.csv", "tracks.geojson",
               "tracks.kml", "tracks.gpx", "tracks.csv", "summary.json", "report.html"});
  const nlohmann::json geo = Json(out_dir + "/tracks.geojson");
  std::vector<std::string> names;
  for (const auto& f : geo["features"]) names.push_back(f["properties"]["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"GPS", "dead reckoning (baseline)"}));
  ExpectStepTimes(Json(out_dir + "/summary.json")["solver"]["steps"],
                  {"read", "prepare_drive", "circles", "baseline", "write.baseline", "report"},
                  process_s);
  const std::string html = Slurp(out_dir + "/report.html");
  for (const char* id : kReportFigureIds)
    EXPECT_NE(html.find(std::string("<svg id=\"") + id + "\""), std::string::npos) << id;
}

// The VN-100 script calibrate exports is a --calibration of its own: the filter runs with the
// same hard and soft iron as from calibration.json.
TEST_F(PipelineTest, FilterTakesTheVn100ScriptAsCalibration) {
  const std::string cal_dir = Out("cal-vn100");
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " calibrate " + Drive() + " -o " + cal_dir, &out), 0)
      << out;
  const std::string script = cal_dir + "/vn100_mag_compensation.txt";
  ASSERT_EQ(RunCommand(NavfuseBinary() + " filter " + Drive() + " --calibration " + script +
                           " -o " + Out("filter-vn100"),
                       &out),
            0)
      << out;
  const nlohmann::json s = Json(Out("filter-vn100") + "/summary.json");
  const nlohmann::json cal = Json(cal_dir + "/calibration.json");
  EXPECT_EQ(s["solver"]["calibration_source"], script);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s["calibration"]["hard_iron_gauss"][i].get<double>(),
                cal["calibration"]["hard_iron_gauss"][i].get<double>(), 1e-8);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(s["calibration"]["soft_iron"][i][k].get<double>(),
                  cal["calibration"]["soft_iron"][i][k].get<double>(), 1e-8);
  }
}

// The CSV's data rows (after the header), one string each.
std::vector<std::string> CsvRows(const std::string& path) {
  std::istringstream in(Slurp(path));
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) rows.push_back(line);
  return rows;
}

double RowTime(const std::string& row) { return std::stod(row.substr(0, row.find(','))); }

// The baseline's per-IMU-epoch CSVs at 5 Hz by default, exact rows of the full-rate files with
// both ends kept; --full-rate-csv writes every IMU sample. The map's dead-reckoning track is at
// 5 Hz either way.
// filter writes the baseline at every IMU sample (DESIGN.md's trajectory.csv); smooth and compare
// write their baseline/ copy at 5 Hz, exact rows of it, unless --full-rate-csv.
TEST_F(PipelineTest, BaselineCsvsOfCompareAtFiveHertzUnlessFullRate) {
  std::string out;
  const std::string filter_dir = Out("filter-full"), compare_dir = Out("compare-5hz");
  const std::string full_dir = filter_dir, default_dir = compare_dir + "/baseline";
  ASSERT_EQ(RunCommand(NavfuseBinary() + " filter " + Drive() + " -o " + filter_dir, &out), 0)
      << out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " compare " + Drive() + " --outage off -o " + compare_dir +
                           " 2>/dev/null",
                       &out),
            0)
      << out;
  std::string info_text;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " info " + Drive() + " --json", &info_text), 0)
      << info_text;
  const nlohmann::json info = nlohmann::json::parse(info_text, nullptr, false);
  ASSERT_TRUE(info.contains("imu")) << info_text;
  const double imu_samples = info["imu"]["count"].get<double>();
  const double duration_s = info["imu"]["duration_s"].get<double>();
  for (const char* name : {"trajectory.csv", "headings.csv", "velocity.csv", "lateral.csv"}) {
    const std::vector<std::string> full = CsvRows(full_dir + "/" + name);
    const std::vector<std::string> fewer = CsvRows(default_dir + "/" + name);
    ASSERT_GT(fewer.size(), 2u) << name;
    EXPECT_NEAR(full.size(), imu_samples, 0.001 * imu_samples) << name;
    EXPECT_NEAR(fewer.size(), 5 * duration_s, 3) << name;
    EXPECT_EQ(fewer.front(), full.front()) << name;
    EXPECT_EQ(fewer.back(), full.back()) << name;
    const std::set<std::string> full_rows(full.begin(), full.end());
    for (size_t i = 0; i < fewer.size(); ++i) {
      ASSERT_TRUE(full_rows.count(fewer[i])) << name << " row " << i << ": " << fewer[i];
      if (i) {
        EXPECT_NEAR(RowTime(fewer[i]) - RowTime(fewer[i - 1]), 0.2, 0.03) << name << " " << i;
      }
    }
  }
  EXPECT_EQ(Slurp(full_dir + "/gps.csv"), Slurp(default_dir + "/gps.csv"));
  // The map's dead reckoning at 5 Hz in both.
  const nlohmann::json geo = Json(filter_dir + "/tracks.geojson");
  ASSERT_EQ(geo["features"].size(), 2u);
  EXPECT_NEAR(geo["features"][1]["properties"]["points"].get<double>(), 5 * duration_s, 3);
  EXPECT_EQ(Json(compare_dir + "/summary.json")["options"]["outputs"]["baseline_csv_interval_s"],
            0.2);
  EXPECT_EQ(Json(filter_dir + "/summary.json")["options"]["outputs"]["baseline_csv_interval_s"], 0);
}

// compare: the table printed is the table in summary.json is the table in the report.
TEST_F(PipelineTest, CompareWritesEverythingWithTheSameNumbersEverywhere) {
  const std::string out_dir = Out("compare");
  std::string out;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(RunCommand(NavfuseBinary() + " compare " + Drive() + " -o " + out_dir +
                           " --outage 40:120 2>/dev/null",
                       &out),
            0)
      << out;
  const double process_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectFiles(out_dir,
              {"summary.json", "report.html", "trajectory.csv", "outage/trajectory.csv",
               "calibration.json", "calibration.yaml", "vn100_mag_compensation.txt",
               "ardupilot.param", "px4.params", "magcal.m", "tracks.geojson", "tracks.kml",
               "tracks.gpx", "tracks.csv", "baseline/trajectory.csv", "baseline/headings.csv",
               "circles/calibration.json", "circles/vn100_mag_compensation.txt"});
  EXPECT_EQ(LastLine(out), "report: " + out_dir + "/report.html");

  const nlohmann::json s = Json(out_dir + "/summary.json");
  ASSERT_EQ(s["command"], "compare");
  // The circles fitted in the drive are graded, as calibrate grades them.
  EXPECT_EQ(s["calibration_verdict"], Json(out_dir + "/circles/calibration.json")["verdict"]);
  EXPECT_TRUE(s["calibration_verdict"]["grade"].is_string()) << s["calibration_verdict"].dump();
  EXPECT_TRUE(s["options"]["calibration"]["verdict"].contains("good_turns"));
  // The smoother's own exports say where their b_z comes from.
  EXPECT_NE(Slurp(out_dir + "/ardupilot.param").find("# COMPASS_OFS_Z from a prior"),
            std::string::npos);
  const nlohmann::json& cmp = s["metrics"]["comparison"];
  ASSERT_TRUE(cmp["rows"].is_array());
  ASSERT_GE(cmp["rows"].size(), 5u);
  const std::string html = Slurp(out_dir + "/report.html");
  ASSERT_NE(html.find("id=\"comparison\""), std::string::npos);
  size_t numbers = 0;
  for (const auto& row : cmp["rows"]) {
    const std::string label = row["label"];
    // The printed line of this row holds each of its numbers, as does the report.
    const size_t at = out.find(label);
    ASSERT_NE(at, std::string::npos) << label << "\n" << out;
    const std::string line = out.substr(at, out.find('\n', at) - at);
    for (const auto& [col, v] : row["values"].items()) {
      if (!v.is_number()) continue;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", v.get<double>());
      EXPECT_NE(line.find(buf), std::string::npos) << label << " " << col << " " << buf;
      EXPECT_NE(html.find(std::string(">") + buf + "<"), std::string::npos) << buf;
      ++numbers;
    }
  }
  EXPECT_GE(numbers, 10u);
  // The best value of each row (where two or more compete) is marked with a '*' in the terminal.
  size_t marked = 0;
  for (const auto& row : cmp["rows"]) {
    ASSERT_TRUE(row.contains("best")) << row.dump();
    if (row["best"].is_null()) continue;
    const std::string label = row["label"];
    const size_t at = out.find(label);
    const std::string line = out.substr(at, out.find('\n', at) - at);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f*",
                  row["values"][row["best"].get<std::string>()].get<double>());
    EXPECT_NE(line.find(buf), std::string::npos) << line;
    ++marked;
  }
  EXPECT_GE(marked, 5u);
  // Which calibration the exports hold, in the terminal and in summary.json.
  EXPECT_NE(out.find("exports: the smoother's calibration (whole drive); circles/: the circles' "
                     "ellipse fit"),
            std::string::npos)
      << out;
  EXPECT_EQ(s["exports"]["top_level"]["source"], "smoother");
  EXPECT_EQ(s["exports"]["circles"]["source"], "circles");
  EXPECT_GT(s["exports_note"].get<std::string>().size(), 100u);
  // End to start against where GPS ends: the smoother follows GPS there, dead reckoning not.
  const auto& ets = s["metrics"]["end_to_start_vs_gps"];
  EXPECT_FALSE(s["metrics"].contains("return_to_start"));
  EXPECT_GT(ets["gps_end_to_start_m"].get<double>(), 0.0);
  EXPECT_LT(ets["smoother_m"].get<double>(), 3.0);
  EXPECT_GT(ets["baseline_dead_reckoning_m"].get<double>(), ets["smoother_m"].get<double>());
  // The magnetometer's field residual: its spread in summary.json (the simulated town's field is
  // 0.01 G per axis), per knot in trajectory.csv.
  const auto& fr = s["metrics"]["field_residual"];
  EXPECT_GT(fr["knots"].get<int>(), 1000);
  EXPECT_GT(fr["sd_across_gauss"].get<double>(), 0.004);
  EXPECT_LT(fr["sd_across_gauss"].get<double>(), 0.015);
  const std::string traj = Slurp(out_dir + "/trajectory.csv");
  EXPECT_NE(traj.substr(0, traj.find('\n')).find(",field_along_gauss,field_across_gauss,mag_used"),
            std::string::npos);
  // The smoother beats dead reckoning through the outages on this drive.
  const auto& o = s["metrics"]["gps_outage"];
  EXPECT_LT(o["smoother"]["rms_m"].get<double>(), o["dead_reckoning"]["rms_m"].get<double>());
  EXPECT_EQ(o["windows_s"].size(), o["per_window"].size());
  // The outage percentage: the windows' max errors over their distance, not a mean of windows.
  double max_sum = 0, distance = 0;
  for (const auto& w : o["per_window"]) {
    max_sum += w["smoother"]["max_m"].get<double>();
    distance += w["distance_m"].get<double>();
  }
  EXPECT_NEAR(o["smoother"]["percent_of_distance"].get<double>(), 100 * max_sum / distance, 1e-6);
  EXPECT_FALSE(o["smoother"].contains("mean_percent_of_distance"));
  ExpectStepTimes(s["solver"]["steps"],
                  {"read", "prepare_drive", "baseline", "solve", "solve.smoother",
                   "solve.smoother.solve_1", "solve.smoother.marginals", "solve.outage",
                   "solve.outage.solve_1", "write.tracks", "report"},
                  process_s);

  // Map tracks: four named tracks, the smoother's inside the simulated town.
  const nlohmann::json geo = Json(out_dir + "/tracks.geojson");
  std::vector<std::string> names;
  for (const auto& f : geo["features"]) names.push_back(f["properties"]["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"GPS", "dead reckoning (baseline)", "smoother",
                                             "smoother, GPS removed in the outage windows"}));
  // The first point of the smoother's track is near the first GPS fix.
  const auto& g0 = geo["features"][0]["geometry"]["coordinates"][0];
  const auto& s0 = geo["features"][2]["geometry"]["coordinates"][0];
  EXPECT_NEAR(g0[0].get<double>(), s0[0].get<double>(), 1e-4);
  EXPECT_NEAR(g0[1].get<double>(), s0[1].get<double>(), 1e-4);

  // The report as a browser shows it.
  if (!HaveTool("chromium")) GTEST_SKIP() << "chromium not installed (Debian package chromium)";
  TempDir work;
  std::string dom, log;
  ASSERT_EQ(DumpDomWithChromium(out_dir + "/report.html", work.path().string(), &dom, &log), 0)
      << log.substr(0, 2000);
  EXPECT_EQ(CheckReportFigures(dom, {"fig-field-residual"}), "");
  EXPECT_NE(dom.find("id=\"comparison\""), std::string::npos);
  // What s_a is here: gravity taken out with the gyro's pitch, not the VN-100's own.
  EXPECT_NE(dom.find("s_a is close to the accelerometer's own scale"), std::string::npos);
}

TEST_F(PipelineTest, SmoothTakesACalibrationFileAsPrior) {
  const std::string cal_dir = Out("cal2");
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " calibrate " + Drive() + " -o " + cal_dir, &out), 0)
      << out;
  const std::string out_dir = Out("smooth");
  ASSERT_EQ(RunCommand(NavfuseBinary() + " smooth " + Drive() + " --calibration " + cal_dir +
                           "/calibration.yaml --outage off -o " + out_dir + " 2>/dev/null",
                       &out),
            0)
      << out;
  const nlohmann::json s = Json(out_dir + "/summary.json");
  EXPECT_EQ(s["command"], "smooth");
  EXPECT_EQ(s["solver"]["calibration_prior"], cal_dir + "/calibration.yaml");
  EXPECT_EQ(s["exports"]["top_level"]["prior"], cal_dir + "/calibration.yaml");
  EXPECT_TRUE(s["exports"]["circles"]["source"].is_null());
  EXPECT_NE(out.find("circles/: not written (circles not searched: --calibration"),
            std::string::npos)
      << out;
  EXPECT_FALSE(s["metrics"].contains("gps_outage"));
  EXPECT_FALSE(std::filesystem::exists(out_dir + "/outage"));
  ExpectFiles(out_dir, {"calibration.json", "report.html", "tracks.gpx"});

  // A broken calibration file is a one-line error naming it.
  const std::string bad = Out("bad.json");
  ASSERT_EQ(RunCommand("echo '{\"calibration\": {\"hard_iron_gauss\": [1, 2]}}' > " + bad), 0);
  out.clear();
  EXPECT_NE(RunCommand(NavfuseBinary() + " smooth " + Drive() + " --calibration " + bad + " -o " +
                           Out("smooth-bad"),
                       &out),
            0);
  EXPECT_NE(out.find(bad), std::string::npos) << out;
  EXPECT_NE(out.find("hard_iron_gauss"), std::string::npos) << out;
}

TEST_F(PipelineTest, CalibrationOfDataWithoutCirclesIsAClearError) {
  // The first 20 s of the drive: standing and pulling away, no full turn.
  const std::string short_log = Out("short.log");
  ASSERT_EQ(RunCommand(NavfuseBinary() + " simulate -o " + short_log + " --truth " +
                       Out("short.json") + " --seed 3 --duration 20"),
            0);
  std::string out;
  EXPECT_NE(RunCommand(NavfuseBinary() + " calibrate " + short_log + " -o " + Out("c3"), &out), 0);
  EXPECT_NE(out.find(short_log), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

// The report says which pitch took gravity out of accel x: at 10 Hz the IMU's own, the
// smoother's choice (model.gyro_pitch_min_rate_hz), not the gyro's that the options ask for.
TEST_F(PipelineTest, ReportNamesTheImusOwnPitchOnASparseImu) {
  const std::string log = Out("ten-hz.log");
  ASSERT_EQ(RunCommand(NavfuseBinary() + " simulate -o " + log + " --truth " + Out("ten-hz.json") +
                       " --seed 2 --duration 300 --imu-rate 10"),
            0);
  const std::string out_dir = Out("smooth-ten-hz");
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " smooth " + log + " --outage off -o " + out_dir, &out), 0)
      << out;
  const std::string html = Slurp(out_dir + "/report.html");
  // (The report escapes the apostrophes.)
  EXPECT_NE(html.find("own pitch (its samples at 10 Hz are too sparse to integrate the gyro"),
            std::string::npos);
  EXPECT_EQ(html.find("pitch held to the IMU"), std::string::npos);
}

// send-calibration through a pseudo-terminal to the emulated VN-100 of `navfuse replay`.
TEST_F(PipelineTest, SendCalibrationWritesRegister23AndSaves) {
  const std::string cal_dir = Out("cal3");
  ASSERT_EQ(RunCommand(NavfuseBinary() + " calibrate " + Drive() + " -o " + cal_dir), 0);
  TempDir links;
  const std::string imu = links.File("imu"), gps = links.File("gps");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string bin = NavfuseBinary();
    const std::string log = links.File("replay.log");
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) dup2(fileno(f), 1), dup2(fileno(f), 2);
    execl(bin.c_str(), bin.c_str(), "replay", Drive().c_str(), "--imu-link", imu.c_str(),
          "--gps-link", gps.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !std::filesystem::exists(imu); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(imu)) << Slurp(links.File("replay.log"));
  std::string out;
  const int rc = RunCommand(
      NavfuseBinary() + " send-calibration " + cal_dir + "/vn100_mag_compensation.txt --imu " + imu,
      &out);
  std::string out_json;
  const int rc_json = RunCommand(
      NavfuseBinary() + " send-calibration " + cal_dir + "/calibration.json --no-save --imu " + imu,
      &out_json);
  std::string out_bad;
  const int rc_bad = RunCommand(
      NavfuseBinary() + " send-calibration " + cal_dir + "/summary.json --imu /nonexistent/tty",
      &out_bad);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("sent and confirmed: $VNWRG,23,"), std::string::npos) << out;
  EXPECT_NE(out.find("sent and confirmed: $VNWNV*57"), std::string::npos) << out;
  EXPECT_NE(out.find("saved to flash"), std::string::npos) << out;
  EXPECT_EQ(rc_json, 0) << out_json;
  EXPECT_EQ(out_json.find("$VNWNV"), std::string::npos) << out_json;
  EXPECT_NE(out_json.find("not saved"), std::string::npos) << out_json;
  EXPECT_NE(rc_bad, 0);
  EXPECT_NE(out_bad.find("/nonexistent/tty"), std::string::npos) << out_bad;
}

}  // namespace
}  // namespace navfuse::testing
