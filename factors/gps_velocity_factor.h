// GpsVelocityFactor: the receiver's own velocity (Doppler: $GPRMC speed and course, or VTG)
// against the trajectory's at the fix time on the IMU clock, t = t_fix - tau. The trajectory
// is interpolated linearly between the two knots around t_ref = t_fix - tau_ref, a reference
// offset near tau (the brackets GpsPositionFactor uses), and the rest of the offset is a
// first-order step along the trajectory's acceleration over a wider span of knots, a < k and
// b > k + 1:
//
//   r = S (v(t_ref) - (tau - tau_ref) a - z),
//   v(t) = V(t) [sin psi(t), cos psi(t)] + omega x_a [cos psi(t), -sin psi(t)],
//   V(t) = V_k + alpha (V_{k+1} - V_k),  psi(t) = psi_k + alpha (psi_{k+1} - psi_k),
//   omega = (psi_{k+1} - psi_k) / dt,  alpha = (t_ref - t_k) / dt,
//   a = Vdot d + V psidot d_perp + x_a (omegadot d_perp - omega psidot d),
//   Vdot = (V_b - V_a) / (t_b - t_a),  psidot = (psi_b - psi_a) / (t_b - t_a),
//   omegadot = ((psi_b - psi) / (t_b - t_ref) - (psi - psi_a) / (t_ref - t_a)) / ((t_b - t_a)/2),
//   d = [sin psi, cos psi], d_perp = [cos psi, -sin psi] at t_ref.
//
// Why the span: with tau inside the interpolation weight (the form GpsPositionFactor keeps),
// the derivative of r in tau is the slope between two knots, and its cross derivative with the
// knots' speed and heading, weighted by the residuals, is curvature Gauss-Newton leaves out:
// near the optimum tau then converged linearly, more slowly the longer the drive against its
// turns (BENCHMARKS.md). The slope over the span has that cross term (t_b - t_a) / dt times
// smaller. The step is first order: keep |tau - tau_ref| small (the smoother re-brackets past
// SmootherOptions::adapt.time_offset_rebracket_s); at 0.05 s its error is 0.05^2 / 2 x the jerk.
//
// z: the reported velocity [east, north] = speed [sin course, cos course], m/s (course true,
// clockwise from north). V: forward speed of the rear-axle centre, m/s; psi: heading, rad
// (the kinematics' convention: no side slip); x_a: the GPS antenna's distance ahead of the
// rear axle, m, which turns give a sideways velocity omega x_a. t_fix: the fix's receive
// time, s; tau: GPS-IMU time offset, s; t_k, dt: time of knot k and the knot interval, s;
// t_a, t_b: times of the span's knots, t_a < t_ref < t_b, s.
// S: square-root information of the velocity error covariance, S^T S = Sigma^-1, s/m.
// In this form a slow car's course noise costs little (the error is at most twice the speed),
// so only a standing car, whose course the receiver holds, needs leaving out. Use with a
// robust loss.
// Blocks: heading_k [1], heading_k1 [1], speed_k [1], speed_k1 [1], gps_time_offset [1],
// antenna_x [1], heading_a [1], heading_b [1], speed_a [1], speed_b [1]. Residual: 2.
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

  // Times relative to any common epoch (keep them small: doubles, not Unix time).
  GpsVelocityFactor(const Eigen::Vector2d& z_enu_m_s, double t_fix_s, double tau_ref_s,
                    double t_k_s, double dt_s, double t_a_s, double t_b_s,
                    const Eigen::Matrix2d& covariance_m2_s2)
      : z_enu_m_s_(z_enu_m_s),
        t_ref_s_(t_fix_s - tau_ref_s),
        tau_ref_s_(tau_ref_s),
        alpha_((t_fix_s - tau_ref_s - t_k_s) / dt_s),
        dt_s_(dt_s),
        t_a_s_(t_a_s),
        t_b_s_(t_b_s),
        sqrt_information_(SqrtInformation<2>(covariance_m2_s2)) {}

  template <typename T>
  bool operator()(const T* heading_k, const T* heading_k1, const T* speed_k, const T* speed_k1,
                  const T* gps_time_offset, const T* antenna_x, const T* heading_a,
                  const T* heading_b, const T* speed_a, const T* speed_b, T* residual) const {
    using std::cos;
    using std::sin;
    const T v = speed_k[0] + alpha_ * (speed_k1[0] - speed_k[0]);
    const T psi = heading_k[0] + alpha_ * (heading_k1[0] - heading_k[0]);
    const T omega = (heading_k1[0] - heading_k[0]) / dt_s_;
    const Eigen::Matrix<T, 2, 1> d(sin(psi), cos(psi)), d_perp(cos(psi), -sin(psi));
    const double span = t_b_s_ - t_a_s_;
    const T v_dot = (speed_b[0] - speed_a[0]) / span;
    const T psi_dot = (heading_b[0] - heading_a[0]) / span;
    const T omega_dot =
        ((heading_b[0] - psi) / (t_b_s_ - t_ref_s_) - (psi - heading_a[0]) / (t_ref_s_ - t_a_s_)) /
        (0.5 * span);
    const Eigen::Matrix<T, 2, 1> accel = v_dot * d + v * psi_dot * d_perp +
                                         antenna_x[0] * (omega_dot * d_perp - omega * psi_dot * d);
    const Eigen::Matrix<T, 2, 1> e = v * d + omega * antenna_x[0] * d_perp -
                                     (gps_time_offset[0] - tau_ref_s_) * accel -
                                     z_enu_m_s_.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& z_enu_m_s, double t_fix_s,
                                     double tau_ref_s, double t_k_s, double dt_s, double t_a_s,
                                     double t_b_s, const Eigen::Matrix2d& covariance_m2_s2) {
    return new ceres::AutoDiffCostFunction<
        GpsVelocityFactor, kResidualSize, kHeadingSize, kHeadingSize, kSpeedSize, kSpeedSize,
        kTimeOffsetSize, kAntennaSize, kHeadingSize, kHeadingSize, kSpeedSize, kSpeedSize>(
        new GpsVelocityFactor(z_enu_m_s, t_fix_s, tau_ref_s, t_k_s, dt_s, t_a_s, t_b_s,
                              covariance_m2_s2));
  }

 private:
  Eigen::Vector2d z_enu_m_s_;
  double t_ref_s_, tau_ref_s_, alpha_, dt_s_, t_a_s_, t_b_s_;
  Eigen::Matrix2d sqrt_information_;
};

}  // namespace navfuse
