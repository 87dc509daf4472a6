// The smoother's initial values from the classical pipeline, and the smoother run with them:
// what every caller of the smoother outside the jobs (tests, benchmarks) uses, so that they
// solve exactly as `navfuse smooth` does.
#pragma once

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// The baseline's series as the smoother's initial values; status is RunBaseline's (an error
// leaves only the note saying so).
SmootherInitialValues InitialValuesFromBaseline(const BaselineResult& baseline,
                                                const Status& status);

// The baseline run for the smoother on its own: with the prior's calibration, else the circles
// found in the drive (else none), the longitudes mended where the GPS track is mirrored
// (estimator/screening/handedness.h).
SmootherInitialValues ClassicalInitialValues(
    const Drive& drive, const SmootherPrior* prior, const FilterOptions& filter = FilterOptions(),
    const CalibrationOptions& calibration = CalibrationOptions());

// RunSmoother and EvaluateOutages with ClassicalInitialValues (when the options ask for them),
// both on the drive with its longitudes mended where the GPS track is mirrored.
Status SmoothDrive(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherProgressCallback& progress, SmootherResult* result);
Status SmoothDriveOutages(const Drive& drive, const SmootherOptions& options,
                          const SmootherPrior* prior, const OutageOptions& outage,
                          const DeadReckoningTrack& dead_reckoning,
                          const SmootherProgressCallback& progress, OutageResult* result);

}  // namespace navfuse
