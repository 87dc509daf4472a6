// The smoother's options made to follow a sparse IMU (a driver left at 1 Hz or 10 Hz instead of
// 40 Hz). Each rule is a floor in median sample intervals, so where samples are denser than the
// floor (every 40 Hz recording) the options are returned unchanged.
//
// The knot rate follows the data rather than the increments interpolating across it: a knot
// interval without a sample of its own would hold a neighbour's rate and a_y, and the lateral and
// accel factors of the knots sharing that sample would count its noise once each, as if
// independent (sigmas too narrow by sqrt(knots per sample)). Knots one sample apart keep every
// factor on samples of its own; the per-knot sigmas are densities scaled with the interval, so
// the answers at rates the knots already followed do not move.
#pragma once

#include <string>

namespace navfuse {

struct SmootherOptions;

struct SmootherImuRateOptions {
  bool follow_imu_rate = true;  // false: the options as given at any rate
  // Knot interval at least this many median sample intervals (knots no denser than samples).
  double knot_intervals = 1.0;
  // A sample stands for at least this many intervals on each side: to the midpoints to its
  // neighbours with up to 50% jitter (the hold in seconds would leave a 1 Hz IMU half covered).
  double hold_intervals = 0.75;
  // The yaw rate fit's half window spans at least this many intervals (5 samples: a quadratic
  // with two degrees of freedom left for the noise).
  double yaw_rate_fit_intervals = 2.5;
  // The samples' white noise is measured over at least +-this many intervals (16 samples give
  // 14 second differences, above knots.sample_noise_min_differences).
  double noise_window_intervals = 8.0;
  // The stop window spans at least stops.min_window_samples intervals (else no 1 Hz knot is
  // ever still).
};

// options with the knot interval, sample hold, yaw-rate fit, noise window and stop window raised
// to their floors for a median sample interval of median_interval_s (s; NaN: unchanged). *note
// says what was raised ("" when nothing was).
SmootherOptions FollowImuRate(const SmootherOptions& options, double median_interval_s,
                              std::string* note);

}  // namespace navfuse
