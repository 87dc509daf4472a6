// BiasRandomWalkFactor: a slowly wandering sensor bias between two bias knots T seconds apart.
//
//   r = (b_{j+1} - b_j) / (sigma_rw * sqrt(T))
//
// b: a bias (gyro z in rad/s, or accel x in m/s^2); sigma_rw: random-walk density, bias
// units per sqrt(s); T: bias knot spacing, s.
// Blocks: bias_j [1], bias_j1 [1]. Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <cmath>

namespace navfuse {

class BiasRandomWalkFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kBiasSize = 1;

  BiasRandomWalkFactor(double sigma_rw_per_sqrt_s, double spacing_s)
      : inv_sigma_(1.0 / (sigma_rw_per_sqrt_s * std::sqrt(spacing_s))) {}

  template <typename T>
  bool operator()(const T* bias_j, const T* bias_j1, T* residual) const {
    residual[0] = (bias_j1[0] - bias_j[0]) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma_rw_per_sqrt_s, double spacing_s) {
    return new ceres::AutoDiffCostFunction<BiasRandomWalkFactor, kResidualSize, kBiasSize,
                                           kBiasSize>(
        new BiasRandomWalkFactor(sigma_rw_per_sqrt_s, spacing_s));
  }

 private:
  double inv_sigma_;
};

}  // namespace navfuse
