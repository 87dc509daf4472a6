// ZeroVelocityFactor: the car stands still at a knot (stationary detection on the IMU and GPS).
//
//   r = V_k / sigma
//
// V_k: forward speed, m/s; sigma: a tight 1-sigma, m/s. Stops are what make the accel bias
// and (with StationaryHeadingFactor) the gyro bias observable without GPS course.
// Blocks: speed_k [1]. Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

namespace navfuse {

class ZeroVelocityFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kSpeedSize = 1;

  explicit ZeroVelocityFactor(double sigma_m_s) : inv_sigma_(1.0 / sigma_m_s) {}

  template <typename T>
  bool operator()(const T* speed_k, T* residual) const {
    residual[0] = speed_k[0] * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma_m_s) {
    return new ceres::AutoDiffCostFunction<ZeroVelocityFactor, kResidualSize, kSpeedSize>(
        new ZeroVelocityFactor(sigma_m_s));
  }

 private:
  double inv_sigma_;
};

}  // namespace navfuse
