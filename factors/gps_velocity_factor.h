// GpsVelocityFactor: the receiver's own velocity (Doppler: $GPRMC speed and course, or VTG)
// against the trajectory's, interpolated linearly between the two knots around the fix time on
// the IMU clock (the same bracket and time offset as GpsPositionFactor):
//
//   r = S (V(t) [sin psi(t), cos psi(t)] + omega x_a [cos psi(t), -sin psi(t)] - z),
//   V(t) = V_k + alpha (V_{k+1} - V_k),  psi(t) = psi_k + alpha (psi_{k+1} - psi_k),
//   omega = (psi_{k+1} - psi_k) / dt,  alpha = (t_fix - tau - t_k) / dt  (t = t_fix - tau)
//
// z: the reported velocity [east, north] = speed [sin course, cos course], m/s (course true,
// clockwise from north). V: forward speed of the rear-axle centre, m/s; psi: heading, rad
// (the kinematics' convention: no side slip); x_a: the GPS antenna's distance ahead of the
// rear axle, m, which turns give a sideways velocity omega x_a. t_fix: the fix's receive
// time, s; tau: GPS-IMU time offset, s; t_k, dt: time of knot k and the knot interval, s.
// S: square-root information of the velocity error covariance, S^T S = Sigma^-1, s/m.
// In this form a slow car's course noise costs little (the error is at most twice the speed),
// so only a standing car, whose course the receiver holds, needs leaving out. Use with a
// robust loss.
// Blocks: heading_k [1], heading_k1 [1], speed_k [1], speed_k1 [1], gps_time_offset [1],
// antenna_x [1]. Residual: 2.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "factors/whitening.h"

namespace navfuse {

class GpsVelocityFactor {
 public:
  static constexpr int kResidualSize = 2;
  static constexpr int kHeadingSize = 1;
  static constexpr int kSpeedSize = 1;
  static constexpr int kTimeOffsetSize = 1;
  static constexpr int kAntennaSize = 1;

  // t_fix_s and t_k_s relative to any common epoch (keep them small: doubles, not Unix time).
  GpsVelocityFactor(const Eigen::Vector2d& z_enu_m_s, double t_fix_s, double t_k_s, double dt_s,
                    const Eigen::Matrix2d& covariance_m2_s2)
      : z_enu_m_s_(z_enu_m_s),
        t_fix_s_(t_fix_s),
        t_k_s_(t_k_s),
        dt_s_(dt_s),
        sqrt_information_(SqrtInformation<2>(covariance_m2_s2)) {}

  template <typename T>
  bool operator()(const T* heading_k, const T* heading_k1, const T* speed_k, const T* speed_k1,
                  const T* gps_time_offset, const T* antenna_x, T* residual) const {
    using std::cos;
    using std::sin;
    const T alpha = (T(t_fix_s_) - gps_time_offset[0] - T(t_k_s_)) / T(dt_s_);
    const T v = speed_k[0] + alpha * (speed_k1[0] - speed_k[0]);
    const T psi = heading_k[0] + alpha * (heading_k1[0] - heading_k[0]);
    const T side = (heading_k1[0] - heading_k[0]) / T(dt_s_) * antenna_x[0];  // omega x_a
    Eigen::Matrix<T, 2, 1> e;
    e[0] = v * sin(psi) + side * cos(psi) - T(z_enu_m_s_[0]);
    e[1] = v * cos(psi) - side * sin(psi) - T(z_enu_m_s_[1]);
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& z_enu_m_s, double t_fix_s, double t_k_s,
                                     double dt_s, const Eigen::Matrix2d& covariance_m2_s2) {
    return new ceres::AutoDiffCostFunction<GpsVelocityFactor, kResidualSize, kHeadingSize,
                                           kHeadingSize, kSpeedSize, kSpeedSize, kTimeOffsetSize,
                                           kAntennaSize>(
        new GpsVelocityFactor(z_enu_m_s, t_fix_s, t_k_s, dt_s, covariance_m2_s2));
  }

 private:
  Eigen::Vector2d z_enu_m_s_;
  double t_fix_s_, t_k_s_, dt_s_;
  Eigen::Matrix2d sqrt_information_;
};

}  // namespace navfuse
