#include "estimator/jobs/initial_values.h"

#include "estimator/screening/handedness.h"

namespace navfuse {
namespace {

// The drive itself, or its copy in *storage with the longitudes negated where the GPS track is
// mirrored, as the jobs' PrepareDrive mends it (one check; the copy only when mirrored).
const Drive& Mended(const Drive& drive, Drive* storage) {
  if (!GpsHandedness(drive).mirrored) return drive;
  *storage = drive;
  NegateLongitudes(storage);
  return *storage;
}

// The baseline for the smoother on a drive already mended.
SmootherInitialValues BaselineOnMended(const Drive& drive, const SmootherPrior* prior,
                                       const FilterOptions& filter,
                                       const CalibrationOptions& calibration) {
  Calibration mag_cal;
  MagCalibrationResult circles;
  if (prior)
    mag_cal = prior->calibration;
  else if (CalibrateMagnetometer(drive, calibration, &circles).ok())
    mag_cal = circles.calibration;
  BaselineResult baseline;
  const Status st = RunBaseline(drive, mag_cal, filter, &baseline);
  return InitialValuesFromBaseline(baseline, st);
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
  return BaselineOnMended(Mended(drive, &mended), prior, filter, calibration);
}

Status SmoothDrive(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherProgressCallback& progress, SmootherResult* result) {
  Drive mended;
  const Drive& d = Mended(drive, &mended);
  SmootherInitialValues initial;
  if (options.init.initialise_from_baseline)
    initial = BaselineOnMended(d, prior, FilterOptions(), CalibrationOptions());
  return RunSmoother(d, options, prior, &initial, progress, result);
}

Status SmoothDriveOutages(const Drive& drive, const SmootherOptions& options,
                          const SmootherPrior* prior, const OutageOptions& outage,
                          const DeadReckoningTrack& dead_reckoning,
                          const SmootherProgressCallback& progress, OutageResult* result) {
  Drive mended;
  const Drive& d = Mended(drive, &mended);
  SmootherInitialValues initial;
  if (options.init.initialise_from_baseline)
    initial = BaselineOnMended(d, prior, FilterOptions(), CalibrationOptions());
  return EvaluateOutages(d, options, prior, &initial, outage, dead_reckoning, progress, result);
}

}  // namespace navfuse
