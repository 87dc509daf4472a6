#include "estimator/jobs/initial_values.h"

#include "estimator/screening/handedness.h"

namespace navfuse {
namespace {

// The drive itself, or its copy in *storage with the longitudes negated where the GPS track is
// mirrored (MendGpsHandedness), as the jobs' PrepareDrive mends it.
const Drive& Mended(const Drive& drive, Drive* storage) {
  if (!GpsHandedness(drive).mirrored) return drive;
  *storage = drive;
  MendGpsHandedness(storage);
  return *storage;
}

}  // namespace

SmootherInitialValues InitialValuesFromBaseline(const BaselineResult& baseline,
                                                const Status& status) {
  SmootherInitialValues v;
  if (!status.ok()) {
    v.missing_note = "baseline failed (" + status.message() + "): the smoother initialised itself";
    return v;
  }
  v.t_s = baseline.series.t_s;
  v.gyro_bias_rad_s = baseline.series.gyro_bias_rad_s;
  v.heading_rad = baseline.series.filter_heading_rad;
  v.x_c_m = baseline.calibration.x_c_m;
  return v;
}

SmootherInitialValues ClassicalInitialValues(const Drive& drive, const SmootherPrior* prior,
                                             const FilterOptions& filter,
                                             const CalibrationOptions& calibration) {
  Drive mended;
  const Drive& d = Mended(drive, &mended);
  Calibration mag_cal;
  MagCalibrationResult circles;
  if (prior)
    mag_cal = prior->calibration;
  else if (CalibrateMagnetometer(d, calibration, &circles).ok())
    mag_cal = circles.calibration;
  BaselineResult baseline;
  const Status st = RunBaseline(d, mag_cal, filter, &baseline);
  return InitialValuesFromBaseline(baseline, st);
}

Status SmoothDrive(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherProgressCallback& progress, SmootherResult* result) {
  Drive mended;
  const Drive& d = Mended(drive, &mended);
  SmootherInitialValues initial;
  if (options.init.initialise_from_baseline) initial = ClassicalInitialValues(d, prior);
  return RunSmoother(d, options, prior, &initial, progress, result);
}

Status SmoothDriveOutages(const Drive& drive, const SmootherOptions& options,
                          const SmootherPrior* prior, const OutageOptions& outage,
                          const DeadReckoningTrack& dead_reckoning,
                          const SmootherProgressCallback& progress, OutageResult* result) {
  Drive mended;
  const Drive& d = Mended(drive, &mended);
  SmootherInitialValues initial;
  if (options.init.initialise_from_baseline) initial = ClassicalInitialValues(d, prior);
  return EvaluateOutages(d, options, prior, &initial, outage, dead_reckoning, progress, result);
}

}  // namespace navfuse
