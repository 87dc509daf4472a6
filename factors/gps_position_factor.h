// GpsPositionFactor: one GPS fix against the trajectory, interpolated linearly between the two
// knots around the fix time on the IMU clock (after GTSAM's GPSFactor, planar), at the antenna
// x_a ahead of the rear axle, plus the receiver's slowly wandering error w (multipath,
// atmosphere: minutes long), interpolated between two wander knots:
//
//   r = S (p(t) + x_a [sin psi(t), cos psi(t)] + (1 - beta) w_i + beta w_{i+1} - z),
//   p(t) = p_k + alpha (p_{k+1} - p_k),  psi(t) = psi_k + alpha (psi_{k+1} - psi_k),
//   alpha = (t_fix - tau - t_k) / dt
//
// p: rear-axle centre [east, north], m; psi: heading, rad, clockwise from north; x_a: the GPS
// antenna's distance ahead of the rear axle along the car's x axis, m.
// z: the fix in the local ENU frame [east, north], m. t_fix: the fix's receive time, s;
// tau: GPS-IMU time offset, s (a fix logged at t was taken at t - tau on the IMU clock); t_k,
// dt: time of knot k and the knot interval, s. alpha may leave [0, 1] slightly while tau moves
// (linear extrapolation keeps the residual smooth in tau). S: square-root information of the
// fix covariance (the white part of the error), S^T S = Sigma^-1, m^-1. beta in [0, 1]: where
// the fix falls between wander knots i and i+1. Use with a robust loss.
// Blocks: position_k [2], position_k1 [2], heading_k [1], heading_k1 [1], gps_time_offset [1],
// antenna_x [1], wander_i [2], wander_i1 [2]. Residual: 2.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "factors/whitening.h"

namespace navfuse {

class GpsPositionFactor {
 public:
  static constexpr int kResidualSize = 2;
  static constexpr int kPositionSize = 2;
  static constexpr int kHeadingSize = 1;
  static constexpr int kTimeOffsetSize = 1;
  static constexpr int kAntennaSize = 1;
  static constexpr int kWanderSize = 2;

  // t_fix_s and t_k_s relative to any common epoch (keep them small: doubles, not Unix time).
  GpsPositionFactor(const Eigen::Vector2d& z_enu_m, double t_fix_s, double t_k_s, double dt_s,
                    double beta, const Eigen::Matrix2d& covariance_m2)
      : z_enu_m_(z_enu_m),
        t_fix_s_(t_fix_s),
        t_k_s_(t_k_s),
        dt_s_(dt_s),
        beta_(beta),
        sqrt_information_(SqrtInformation<2>(covariance_m2)) {}

  template <typename T>
  bool operator()(const T* position_k, const T* position_k1, const T* heading_k,
                  const T* heading_k1, const T* gps_time_offset, const T* antenna_x,
                  const T* wander_i, const T* wander_i1, T* residual) const {
    using std::cos;
    using std::sin;
    const T alpha = (T(t_fix_s_) - gps_time_offset[0] - T(t_k_s_)) / T(dt_s_);
    const T psi = heading_k[0] + alpha * (heading_k1[0] - heading_k[0]);
    const T arm[2] = {antenna_x[0] * sin(psi), antenna_x[0] * cos(psi)};
    Eigen::Matrix<T, 2, 1> e;
    for (int i = 0; i < 2; ++i)
      e[i] = position_k[i] + alpha * (position_k1[i] - position_k[i]) + arm[i] +
             T(1.0 - beta_) * wander_i[i] + T(beta_) * wander_i1[i] - T(z_enu_m_[i]);
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& z_enu_m, double t_fix_s, double t_k_s,
                                     double dt_s, double beta,
                                     const Eigen::Matrix2d& covariance_m2) {
    return new ceres::AutoDiffCostFunction<GpsPositionFactor, kResidualSize, kPositionSize,
                                           kPositionSize, kHeadingSize, kHeadingSize,
                                           kTimeOffsetSize, kAntennaSize, kWanderSize, kWanderSize>(
        new GpsPositionFactor(z_enu_m, t_fix_s, t_k_s, dt_s, beta, covariance_m2));
  }

 private:
  Eigen::Vector2d z_enu_m_;
  double t_fix_s_, t_k_s_, dt_s_, beta_;
  Eigen::Matrix2d sqrt_information_;
};

}  // namespace navfuse
