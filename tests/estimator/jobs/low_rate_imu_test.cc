// The real recordings with their IMU decimated in memory to 10 Hz and 1 Hz (every 4th / 40th
// sample, GPS untouched), as a driver left at a low rate would have logged them: the circles
// are found with the 40 Hz turn count, the drive's summary says the rate is low and reports its
// heading and outage figures with their sigma, and the estimates cover the 40 Hz ones.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/recording.h"
#include "estimator/jobs/pipeline.h"
#include "estimator/outputs/summary.h"
#include "tests/imu_decimation.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::KeepEveryNthImuSample;
using testing::SharedDataset;

Drive Read(const std::vector<std::string>& rel) {
  std::vector<std::string> paths;
  for (const std::string& r : rel) paths.push_back(SharedDataset(r));
  Drive d;
  const Status st = ReadRecordings(paths, ReadOptions(), &d);
  EXPECT_TRUE(st.ok()) << st.message();
  return d;
}

// summary.json of the job, computed in memory; null on an error (reported).
nlohmann::json Summary(const Drive& d, const std::string& command,
                       const std::optional<CalibrationFile>& calibration = std::nullopt) {
  JobRequest request;
  request.command = command;
  request.inputs = {"decimated recording"};
  request.calibration = calibration;
  request.calibration_options.bootstrap_samples = 40;
  std::unique_ptr<JobRun> run;
  const Status st = ComputeJob(d, request, &run);
  EXPECT_TRUE(st.ok()) << command << ": " << st.message();
  return st.ok() ? run->SummaryJson(request) : nlohmann::json();
}

// Turns counted (either sense: the recordings circle left).
double Turns(const nlohmann::json& s, const char* key = "gyro_sweep_turns") {
  return std::abs(NumberAt(s["metrics"]["circles"], key));
}

TEST(LowRateImu, CirclesAreFoundWithTheFortyHertzTurnCountAtTenAndOneHertz) {
  const std::vector<std::vector<std::string>> circles = {
      {"nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"},
      {"nu-f24-shrirag10/circles.mat"},
      {"nu-f25-rhoque-circles/going_in_circles1"}};
  for (const auto& rel : circles) {
    NAVFUSE_REQUIRE_DATASET(rel.front());
    const Drive d = Read(rel);
    const nlohmann::json full = Summary(d, "calibrate");
    ASSERT_FALSE(full.is_null()) << rel.front();
    const double turns = Turns(full);
    EXPECT_GT(turns, 3.5) << rel.front();
    EXPECT_FALSE(full["imu_rate_low"].get<bool>());
    EXPECT_NEAR(full["imu_rate_hz"].get<double>(), 40, 2);
    for (size_t n : {4, 40}) {
      const nlohmann::json s = Summary(KeepEveryNthImuSample(d, n), "calibrate");
      ASSERT_FALSE(s.is_null()) << rel.front() << " every " << n << "th sample";
      EXPECT_NEAR(Turns(s), turns, 0.1 * turns) << rel.front() << " every " << n;
      EXPECT_NEAR(Turns(s, "yaw_sweep_turns"), turns, 0.1 * turns) << rel.front() << " every " << n;
      EXPECT_EQ(s["imu_rate_low"].get<bool>(), n == 40) << rel.front();
      std::printf("%s every %zuth: %.2f turns (40 Hz %.2f), hard iron x %.4f (40 Hz %.4f)\n",
                  rel.front().c_str(), n, Turns(s), turns,
                  s["calibration"]["hard_iron_gauss"][0].get<double>(),
                  full["calibration"]["hard_iron_gauss"][0].get<double>());
    }
  }
}

// The calibration of the circles at the drive's rate, as the user would pass it.
CalibrationFile CirclesCalibration(const Drive& circles) {
  JobRequest request;
  request.command = "calibrate";
  request.calibration_options.bootstrap_samples = 40;
  std::unique_ptr<JobRun> run;
  EXPECT_TRUE(ComputeJob(circles, request, &run).ok());
  CalibrationFile f;
  f.path = "circles";
  const nlohmann::json s = run->SummaryJson(request);
  f.sigma = Calibration();
  EXPECT_EQ(CalibrationFromJson(s["calibration"], &f.calibration, &f.sigma), "");
  return f;
}

TEST(LowRateImu, OneHertzDriveIsFlaggedAndItsEstimatesCoverTheFortyHertzOnes) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/first_test");
  const Drive circles =
      Read({"nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"});
  const Drive drive = Read({"nu-s24-freecode23/first_test"});
  nlohmann::json by_rate[2];
  for (int i = 0; i < 2; ++i) {
    const size_t n = i == 0 ? 1 : 40;
    by_rate[i] = Summary(KeepEveryNthImuSample(drive, n), "compare",
                         CirclesCalibration(KeepEveryNthImuSample(circles, n)));
    ASSERT_FALSE(by_rate[i].is_null());
  }
  const nlohmann::json &full = by_rate[0], &slow = by_rate[1];
  EXPECT_FALSE(full["imu_rate_low"].get<bool>());
  EXPECT_TRUE(slow["imu_rate_low"].get<bool>());
  EXPECT_NEAR(slow["imu_rate_hz"].get<double>(), 1, 0.05);
  EXPECT_NE(slow["notes"][0].get<std::string>().find("1 Hz"), std::string::npos);
  for (const nlohmann::json* s : {&full, &slow}) {
    const nlohmann::json& h = (*s)["metrics"]["heading_error_deg"]["smoother"];
    const nlohmann::json& g = (*s)["metrics"]["gps_outage"]["smoother"];
    EXPECT_GT(NumberAt(h, "rms_deg"), 0);
    EXPECT_GT(NumberAt(h, "sigma_rms_deg"), 0);
    EXPECT_GT(NumberAt(g, "rms_m"), 0);
    EXPECT_GT(NumberAt(g, "rms_sigma_m"), 0);
  }
  for (const char* key : {"velocity_scale", "x_c_m", "heading_offset_deg"}) {
    const double a = full["calibration"][key].get<double>();
    const double b = slow["calibration"][key].get<double>();
    const double sb = slow["calibration"]["sigma"][key].get<double>();
    std::printf("%s: 40 Hz %.4f, 1 Hz %.4f +- %.4f\n", key, a, b, sb);
    EXPECT_LT(std::abs(b - a), 3 * sb) << key;
  }
  EXPECT_NEAR(slow["calibration"]["velocity_scale"].get<double>(), 1.0, 0.1);
}

// At 10 Hz a knot interval holds two samples, and their means keep the engine's vibration: the
// slow rotation measured from them once let shrirag10's outage re-solve take 100-190 knots of
// driving a phase for stops (outage RMS 11.1 m against 3.2 m at 40 Hz).
TEST(LowRateImu, TenHertzOutageWindowsFindNoStopsWhereTheCarDrives) {
  NAVFUSE_REQUIRE_DATASET("nu-f24-shrirag10/drive.mat");
  const Drive drive = Read({"nu-f24-shrirag10/drive.mat"});
  double outage[2];
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json s = Summary(i == 0 ? drive : KeepEveryNthImuSample(drive, 4), "smooth");
    ASSERT_FALSE(s.is_null());
    outage[i] = NumberAt(s["metrics"]["gps_outage"]["smoother"], "rms_m");
  }
  std::printf("shrirag10 outage RMS: 40 Hz %.2f m, 10 Hz %.2f m\n", outage[0], outage[1]);
  EXPECT_LT(outage[1], 1.5 * outage[0]);
}

}  // namespace
}  // namespace navfuse
