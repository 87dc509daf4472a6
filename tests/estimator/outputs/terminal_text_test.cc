// What the jobs print: the solver's outcome in words, not Ceres' termination type.
#include "estimator/outputs/terminal_text.h"

#include <gtest/gtest.h>

namespace navfuse {
namespace {

SmootherResult Solved(const std::string& termination, bool converged, int iterations) {
  SmootherResult r;
  r.termination = termination;
  r.converged = converged;
  r.iterations = iterations;
  r.wall_s = 0.644;
  return r;
}

TEST(SolverOutcomeLine, SaysWhatHappenedInWords) {
  EXPECT_EQ(SolverOutcomeLine(Solved("CONVERGENCE", true, 6)),
            "smoother: converged after 6 iterations in 0.64 s\n");
  EXPECT_EQ(SolverOutcomeLine(Solved("CONVERGENCE", true, 1)),
            "smoother: converged after 1 iteration in 0.64 s\n");
  EXPECT_EQ(SolverOutcomeLine(Solved("NO_CONVERGENCE", false, 50)),
            "smoother: not converged: stopped at the iteration limit after 50 iterations in "
            "0.64 s (raise --max-iterations)\n");
  EXPECT_EQ(SolverOutcomeLine(Solved("USER_FAILURE", false, 3)),
            "smoother: stopped after 3 iterations in 0.64 s, not converged (Ceres: "
            "USER_FAILURE)\n");
}

TEST(SolverOutcomeLine, OpensTheSmootherText) {
  const SmootherResult r = Solved("CONVERGENCE", true, 6);
  const std::string text = SmootherText(r, false, nlohmann::json::object(),
                                        nlohmann::json::object(), nullptr, OutageOptions());
  EXPECT_EQ(text.rfind("smoother: converged after 6 iterations in 0.64 s\n", 0), 0u) << text;
  EXPECT_EQ(text.find("CONVERGENCE"), std::string::npos) << text;
}

// The estimators by name, not by their summary.json keys.
TEST(SmootherText, NamesTheEstimatorsInWords) {
  const nlohmann::json metrics = {{"heading_error_deg",
                                   {{"raw_mag", {{"rms_deg", 39.5}}},
                                    {"vn100_yaw", {{"rms_deg", 3.81}}},
                                    {"calibrated_mag", {{"rms_deg", 3.42}}},
                                    {"smoother", {{"rms_deg", 1.89}}}}}};
  const std::string text =
      SmootherText(Solved("CONVERGENCE", true, 6), false, nlohmann::json::object(), metrics,
                   nullptr, OutageOptions());
  for (const char* label :
       {"raw magnetometer", "VN-100 yaw", "calibrated magnetometer", "smoother"})
    EXPECT_NE(text.find(std::string("\n  ") + label + " "), std::string::npos) << text;
  for (const char* key : {"raw_mag", "vn100_yaw", "calibrated_mag"})
    EXPECT_EQ(text.find(key), std::string::npos) << text;
}

TEST(ClosingLines, SaysWhatALowImuRateLimitsBeforeTheFiles) {
  nlohmann::json summary = {{"flags", nlohmann::json::array()},
                            {"imu_rate_low", true},
                            {"imu_rate_note", "the IMU is logged at 1 Hz"}};
  const std::string low = ClosingLines(summary, 3, "out", "", "out/report.html");
  EXPECT_EQ(low.rfind("note: the IMU is logged at 1 Hz\nwrote 3 files into out\n", 0), 0u) << low;
  summary["imu_rate_low"] = false;
  EXPECT_EQ(ClosingLines(summary, 3, "out", "", "out/report.html").find("note:"),
            std::string::npos);
}

}  // namespace
}  // namespace navfuse
