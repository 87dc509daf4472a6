// GpsWanderFactor: the slowly wandering part of a GPS puck's error (multipath, atmosphere; it
// lasts for minutes) as a first-order Gauss-Markov process between wander knots T apart:
//
//   w_{i+1} = phi w_i + n,  phi = exp(-T / tau),  n ~ N(0, sigma^2 (1 - phi^2) I)
//   r = (w_{i+1} - phi w_i) / (sigma sqrt(1 - phi^2))
//
// w: [east, north] error of the fixes, m; sigma: stationary 1-sigma per axis, m; tau: time
// constant, s. Without it a white GPS model believes every fix and the trajectory follows the
// wander; with it the IMU and the vehicle model decide the shape over tau.
// Blocks: wander_i [2], wander_i1 [2]. Residual: 2.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <cmath>

namespace navfuse {

class GpsWanderFactor {
 public:
  static constexpr int kResidualSize = 2;
  static constexpr int kWanderSize = 2;

  GpsWanderFactor(double sigma_m, double tau_s, double spacing_s)
      : phi_(std::exp(-spacing_s / tau_s)),
        inv_sigma_(1.0 / (sigma_m * std::sqrt(1.0 - phi_ * phi_))) {}

  template <typename T>
  bool operator()(const T* wander_i, const T* wander_i1, T* residual) const {
    for (int a = 0; a < 2; ++a) residual[a] = (wander_i1[a] - T(phi_) * wander_i[a]) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma_m, double tau_s, double spacing_s) {
    return new ceres::AutoDiffCostFunction<GpsWanderFactor, kResidualSize, kWanderSize,
                                           kWanderSize>(
        new GpsWanderFactor(sigma_m, tau_s, spacing_s));
  }

 private:
  double phi_;
  double inv_sigma_;
};

}  // namespace navfuse
