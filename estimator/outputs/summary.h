// summary.json (DESIGN.md), shared by calibrate, filter, smooth and compare:
//   {"command": ..., "inputs": [...], "imu_rate_hz": ..., "imu_rate_low": ..., "calibration": {...
//   "sigma": {...}}, "metrics": {...},
//    "solver": {...}, "options": {...}, "notes": [...]}
// Each command fills what it knows; the smoother adds its own metrics next to the baseline's
// (metrics is a free JSON object: one sub-object per estimator or per check).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/status.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/calibration.h"
#include "estimator/common/step_times.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

struct Summary {
  std::string command;              // "calibrate", "filter", "smooth", "compare"
  std::vector<std::string> inputs;  // the recordings read
  // The IMU's median logging rate, Hz (NaN: no IMU), and whether it is low enough to limit what
  // can be estimated (estimator/common/imu_rate.h); the note says what it limits.
  double imu_rate_hz = kNaN;
  bool imu_rate_low = false;
  std::string imu_rate_note;
  Calibration calibration;
  bool has_sigma = false;
  Calibration sigma;
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json solver = nlohmann::json::object();
  nlohmann::json options = nlohmann::json::object();  // effective options, to reproduce a run
  std::vector<std::string> notes;
  // What data screening found (estimator/screening.h FlagsToJson): [{kind, t_begin_s, ...}].
  nlohmann::json flags = nlohmann::json::array();
  // The circles calibration's verdict (calibration_verdict.h VerdictToJson), written as top-level
  // "calibration_verdict"; null (left out) where no circles were fitted.
  nlohmann::json calibration_verdict;
};

// NaN is written as null (JSON has no NaN).
nlohmann::json SummaryToJson(const Summary& s);
Status WriteSummaryJson(const Summary& s, const std::string& path);
// A number, or null where it is not finite (JSON has no NaN).
nlohmann::json JsonNumber(double v);
// The reverse: object[key] as a double, NaN where it is absent, null or not a number.
double NumberAt(const nlohmann::json& object, const std::string& key);
// Writes any JSON value to a file (pretty, 2 spaces), NaN as null.
Status WriteJsonFile(const nlohmann::json& j, const std::string& path);

// Building blocks, so that every command writes the same shapes.
nlohmann::json HeadingErrorToJson(const HeadingError& e);
nlohmann::json DeadReckoningErrorToJson(const DeadReckoningError& e);
nlohmann::json LateralCheckToJson(const LateralCheck& l);
// [{"step": name, "seconds": s}, ...] in the order the steps ran.
nlohmann::json StepTimesToJson(const StepTimes& steps);
// With the verdict's thresholds as "verdict".
nlohmann::json CalibrationOptionsToJson(const CalibrationOptions& o, const VerdictOptions& verdict);
nlohmann::json FilterOptionsToJson(const FilterOptions& o);
// The smoother's options as summary.json "options" (every field, to reproduce a run).
nlohmann::json SmootherOptionsToJson(const SmootherOptions& o);
// The calibrate command's metrics: circles found, both fits, residuals.
nlohmann::json MagCalibrationMetricsJson(const MagCalibrationResult& r);
// The filter command's metrics: "heading_error_deg" {estimator: {...}}, "dead_reckoning",
// "lateral", "velocity", "stops".
nlohmann::json BaselineMetricsJson(const BaselineResult& r);

}  // namespace navfuse
