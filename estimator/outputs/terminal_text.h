// What each job prints when it is done (JobOutput::text): its main estimates, the comparison or
// the heading errors, then the data flags, what was written and where the report is.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "estimator/classical/baseline.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// summary: summary.json (its "flags", and its "imu_rate_low" with "imu_rate_note": a note on what
// a low IMU rate limits); files: how many were written into dir; what: said after the dir (may be
// empty); report: the report's path.
std::string ClosingLines(const nlohmann::json& summary, size_t files, const std::string& dir,
                         const std::string& what, const std::string& report);

// calibrate: the circles' span (from t0_s, the first IMU sample), hard iron, the ellipse.
std::string CalibrateText(const MagCalibrationResult& r, const CalibrationVerdict& verdict,
                          double t0_s);
// filter: heading errors, dead reckoning drift, x_c.
std::string FilterText(const BaselineResult& r);
// "smoother: converged after 6 iterations in 0.64 s" (or why it stopped), with a line end.
std::string SolverOutcomeLine(const SmootherResult& r);
// smooth and compare: the solve and the estimates; then compare's comparison table
// (comparison), or smooth's heading errors from metrics and the outage drift (outage may be
// null; outage_options as requested).
std::string SmootherText(const SmootherResult& r, bool compare, const nlohmann::json& comparison,
                         const nlohmann::json& metrics, const OutageResult* outage,
                         const OutageOptions& outage_options);

}  // namespace navfuse
