#include "estimator/smoother/imu_rate_options.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "drivers/format.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

SmootherOptions FollowImuRate(const SmootherOptions& options, double median_interval_s,
                              std::string* note) {
  SmootherOptions o = options;
  note->clear();
  const SmootherImuRateOptions& r = options.imu_rate;
  if (!r.follow_imu_rate || !(median_interval_s > 0) || !std::isfinite(median_interval_s)) return o;
  std::vector<std::string> raised;
  auto floor_at = [&](const char* name, double* value, double floor) {
    if (*value >= floor) return;
    raised.push_back(Printf("%s %.3g -> %.3g s", name, *value, floor));
    *value = floor;
  };
  const double dt = median_interval_s;
  floor_at("knot_interval_s", &o.knots.knot_interval_s, r.knot_intervals * dt);
  floor_at("max_sample_hold_s", &o.knots.max_sample_hold_s, r.hold_intervals * dt);
  floor_at("yaw_rate_fit_half_window_s", &o.knots.yaw_rate_fit_half_window_s,
           r.yaw_rate_fit_intervals * dt);
  floor_at("yaw_rate_noise_window_s", &o.knots.yaw_rate_noise_window_s,
           r.noise_window_intervals * dt);
  floor_at("stationary_window_s", &o.stops.stationary_window_s, o.stops.min_window_samples * dt);
  if (raised.empty()) return o;
  o.knots.sample_noise_floors_sigma = true;
  raised.push_back("the accel and lateral sigmas floored at the samples' own noise");
  std::string list;
  for (const std::string& s : raised) list += (list.empty() ? "" : ", ") + s;
  *note =
      Printf("IMU median interval %.3g s (%.3g Hz): options raised to follow it: ", dt, 1.0 / dt) +
      list;
  return o;
}

}  // namespace navfuse
