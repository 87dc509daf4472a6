// Where a calibration came from, for the calibration exports (CalibrationProvenance): the
// circles' ellipse fit or the smoother's whole-drive estimate.
#pragma once

#include <string>
#include <vector>

#include "drivers/drive.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/outputs/exports.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// inputs: the files the recording was read from; the verdict and its b_z note go into every
// export.
CalibrationProvenance CirclesProvenance(const MagCalibrationResult& r,
                                        const CalibrationVerdict& verdict,
                                        const std::vector<std::string>& inputs);
CalibrationProvenance SmootherProvenance(const SmootherResult& r, const Drive& drive,
                                         const std::vector<std::string>& inputs);

}  // namespace navfuse
