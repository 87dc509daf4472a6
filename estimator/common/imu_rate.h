// The IMU's logging rate, measured from its time stamps, and whether it is low enough to limit
// what the estimators can resolve (a driver left at 1 Hz instead of 40 Hz).
#pragma once

#include <string>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

struct ImuRateOptions {
  // Below this median rate, Hz, the IMU is "low rate": its samples are sparser than the
  // smoother's 5 Hz knots, so knots, windows and stop detection follow the data and turns
  // shorter than a few samples are not resolved.
  double low_below_hz = 5.0;
};

struct ImuRate {
  double median_interval_s = 0;  // median of the positive, finite sample intervals, s; NaN: none
  double hz = 0;                 // 1 / median_interval_s, Hz; NaN: none
  bool low = false;              // hz below ImuRateOptions::low_below_hz
};

ImuRate MeasureImuRate(const std::vector<ImuSample>& imu, const ImuRateOptions& options = {});

// One line for the terminal and summary.json notes on what a low rate limits; "" when not low.
std::string ImuRateNote(const ImuRate& rate);

}  // namespace navfuse
