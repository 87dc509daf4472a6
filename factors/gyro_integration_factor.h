// GyroIntegrationFactor: heading between two knots from the z gyro integrated over the IMU
// samples between them.
//
//   r = (psi_{k+1} - psi_k - (dpsi_meas - b_g * dt)) / sigma
//
// psi: heading, rad, clockwise from true north (unwrapped: no 2 pi jumps between knots).
// dpsi_meas = sum_i omega_z,i * dt_i, rad (body z down, so positive z is a right turn and
// increases psi). b_g: z gyro bias, rad/s, of the bias knot holding this interval.
// sigma: gyro angle random walk * sqrt(dt), rad.
// Blocks: heading_k [1], heading_k1 [1], gyro_bias [1]. Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

namespace navfuse {

class GyroIntegrationFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kHeadingSize = 1;
  static constexpr int kGyroBiasSize = 1;

  GyroIntegrationFactor(double delta_heading_rad, double dt_s, double sigma_rad)
      : delta_heading_rad_(delta_heading_rad), dt_s_(dt_s), inv_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* heading_k, const T* heading_k1, const T* gyro_bias, T* residual) const {
    residual[0] =
        (heading_k1[0] - heading_k[0] - (delta_heading_rad_ - gyro_bias[0] * dt_s_)) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double delta_heading_rad, double dt_s, double sigma_rad) {
    return new ceres::AutoDiffCostFunction<GyroIntegrationFactor, kResidualSize, kHeadingSize,
                                           kHeadingSize, kGyroBiasSize>(
        new GyroIntegrationFactor(delta_heading_rad, dt_s, sigma_rad));
  }

 private:
  double delta_heading_rad_;
  double dt_s_;
  double inv_sigma_;
};

}  // namespace navfuse
