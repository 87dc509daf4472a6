// KinematicsFactor: position between two knots from speed and heading, no side slip (the
// non-holonomic constraint of DESIGN.md), midpoint rule over the knot interval:
//
//   r = S (p_{k+1} - p_k - dt * Vm * [sin(psi_m), cos(psi_m)])
//   Vm = (V_k + V_{k+1}) / 2,  psi_m = (psi_k + psi_{k+1}) / 2
//
// p: [east, north] of the rear-axle centre in the local ENU frame, m. V: forward speed, m/s.
// psi: heading, rad, clockwise from north (east velocity V sin psi, north V cos psi).
// S: square-root information of the 2x2 process-noise covariance (side slip, speed and heading
// change inside the interval), S^T S = Sigma^-1, m^-1.
// Blocks: position_k [2], position_k1 [2], heading_k [1], heading_k1 [1], speed_k [1],
// speed_k1 [1]. Residual: 2.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "factors/whitening.h"

namespace navfuse {

class KinematicsFactor {
 public:
  static constexpr int kResidualSize = 2;
  static constexpr int kPositionSize = 2;
  static constexpr int kHeadingSize = 1;
  static constexpr int kSpeedSize = 1;

  KinematicsFactor(double dt_s, const Eigen::Matrix2d& covariance_m2)
      : dt_s_(dt_s), sqrt_information_(SqrtInformation<2>(covariance_m2)) {}

  template <typename T>
  bool operator()(const T* position_k, const T* position_k1, const T* heading_k,
                  const T* heading_k1, const T* speed_k, const T* speed_k1, T* residual) const {
    using std::cos;
    using std::sin;
    const T v_mid = T(0.5) * (speed_k[0] + speed_k1[0]);
    const T psi_mid = T(0.5) * (heading_k[0] + heading_k1[0]);
    Eigen::Matrix<T, 2, 1> e;
    e[0] = position_k1[0] - position_k[0] - T(dt_s_) * v_mid * sin(psi_mid);
    e[1] = position_k1[1] - position_k[1] - T(dt_s_) * v_mid * cos(psi_mid);
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(double dt_s, const Eigen::Matrix2d& covariance_m2) {
    return new ceres::AutoDiffCostFunction<KinematicsFactor, kResidualSize, kPositionSize,
                                           kPositionSize, kHeadingSize, kHeadingSize, kSpeedSize,
                                           kSpeedSize>(new KinematicsFactor(dt_s, covariance_m2));
  }

 private:
  double dt_s_;
  Eigen::Matrix2d sqrt_information_;
};

}  // namespace navfuse
