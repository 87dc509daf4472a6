// What a job computed, as the outputs (report data, map tracks, provenance) take it: the drive it
// used, the magnetometer calibration its baseline ran with, and each estimator's result.
#pragma once

#include <string>

#include "drivers/drive.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/calibration.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// The magnetometer calibration the baseline runs with: the circles' fit, or the file the user
// gave, else none.
struct BaselineCalibration {
  Calibration calibration;  // identity when none
  Calibration sigma;
  std::string source = "none (raw magnetometer)";
  bool have_circles = false;  // circles found in the drive; then circles holds their fit
  MagCalibrationResult circles;
  CalibrationVerdict verdict;  // of the circles' fit, where have_circles
};

// Pointers are null where the job did not run that part (or it failed).
struct JobResults {
  const Drive* drive = nullptr;  // as the estimators saw it (screened, longitudes mended)
  BaselineCalibration baseline_calibration;
  const BaselineResult* baseline = nullptr;
  const SmootherResult* smoother = nullptr;
  const OutageResult* outage = nullptr;  // the re-solve without the outage windows' fixes
};

}  // namespace navfuse
