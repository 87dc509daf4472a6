#include "estimator/common/imu_rate.h"

#include <cmath>
#include <string>

#include "drivers/format.h"
#include "estimator/common/numeric.h"

namespace navfuse {

ImuRate MeasureImuRate(const std::vector<ImuSample>& imu, const ImuRateOptions& options) {
  std::vector<double> dt;
  dt.reserve(imu.size());
  for (size_t i = 1; i < imu.size(); ++i) {
    const double d = imu[i].t_s - imu[i - 1].t_s;
    if (d > 0 && std::isfinite(d)) dt.push_back(d);
  }
  ImuRate r;
  r.median_interval_s = dt.empty() ? kNaN : Median(std::move(dt));
  r.hz = 1.0 / r.median_interval_s;
  r.low = std::isfinite(r.hz) && r.hz < options.low_below_hz;
  return r;
}

std::string ImuRateNote(const ImuRate& rate) {
  if (!rate.low) return "";
  return Printf(
      "the IMU is logged at %.3g Hz (a VN-100 runs at 40 Hz): knots, stop windows and turn "
      "counting follow the samples, turns and speed changes shorter than a few samples are not "
      "resolved, and the smoother's accel and lateral sigmas are floored at the samples' "
      "scatter, so velocity_scale and x_c come with wider sigmas (expect GPS-outage drift a few "
      "times the 40 Hz figure)",
      rate.hz);
}

}  // namespace navfuse
