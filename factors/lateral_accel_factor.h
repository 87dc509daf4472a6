// LateralAccelFactor: accel y against the planar vehicle model, averaged over the IMU samples
// of one knot interval (DESIGN.md):
//
//   cos(m) a_y,i - sin(m) a_x,i = omega_i * V(t_i) + omegadot_i * x_c + b_y,
//   omega_i = omega_z,i - b_g,
//   V(t_i) = (1 - alpha_i) V_k + alpha_i V_{k+1},  alpha_i = (t_i - t_k) / dt
//
// averaged over the n samples:
//
//   r = (cos(m) ay_mean - sin(m) ax_mean - b_y - V_k (w0 - b_g c0) - V_{k+1} (w1 - b_g c1)
//        - x_c * wdot_mean) / sigma
//
// ay_mean = mean a_y (m/s^2, y right, gravity from roll already removed when known), ax_mean =
// mean a_x less gravity from pitch; m: the mount's yaw (accel_velocity_factor.h), which turns
// the forward acceleration into accel y,
// w0 = mean omega_z (1 - alpha), w1 = mean omega_z alpha (rad/s), c0 = mean (1 - alpha),
// c1 = mean alpha, wdot_mean = mean yaw acceleration (rad/s^2). b_y: lateral accel bias (m/s^2,
// mounting roll and accel offset). sigma: lateral noise density / sqrt(dt), m/s^2, so that the
// information per second of driving does not depend on the knot rate.
//
// wdot_mean is differenced from the measured yaw rate and carries its noise, variance s_w^2
// (omega_dot_variance): regressed on it, x_c comes out short by var(noise) / var(wdot) (errors
// in variables). The residual is therefore whitened by sqrt(sigma^2 + x_c^2 s_w^2), which is
// the least-squares profile of the same factor with the true wdot as a latent variable:
// minimising it gives the consistent (Deming) estimate. s_w = 0 is the plain form.
// That estimate is consistent only with the right ratio of the two variances. sigma is the
// noise level the drive's residuals show over seconds (it weighs the factor against the
// others); where the knot's own a_y noise variance v is known (accel_y_mean_variance, from
// the samples' scatter), the ratio is taken from it instead: sigma sqrt(1 + x_c^2 s_w^2 / v).
// With sigma above that noise (a floor, slow errors) the plain ratio shrinks x_c (by 3 cm on
// simulated 40-minute drives with half the road vibration), below it x_c overshoots.
// Blocks: speed_k [1], speed_k1 [1], gyro_bias [1], x_c [1], lateral_bias [1], mount_yaw [1].
// Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <cmath>

namespace navfuse {

struct LateralIncrement {
  double accel_y_mean_m_s2 = 0;  // ay_mean
  double omega_w0_rad_s = 0;     // w0
  double omega_w1_rad_s = 0;     // w1
  double weight_c0 = 0.5;        // c0
  double weight_c1 = 0.5;        // c1
  double omega_dot_mean_rad_s2 = 0;
  double omega_dot_variance_rad2_s4 = 0;   // s_w^2, noise variance of omega_dot_mean
  double accel_y_mean_variance_m2_s4 = 0;  // v, noise variance of accel_y_mean; 0: unknown
  double accel_x_mean_m_s2 = 0;            // ax_mean
};

class LateralAccelFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kSpeedSize = 1;
  static constexpr int kGyroBiasSize = 1;
  static constexpr int kXcSize = 1;
  static constexpr int kLateralBiasSize = 1;
  static constexpr int kMountYawSize = 1;

  LateralAccelFactor(const LateralIncrement& inc, double sigma_m_s2)
      : inc_(inc), sigma2_(sigma_m_s2 * sigma_m_s2) {}

  // The error before whitening, m/s^2: measured a_y minus the model.
  template <typename T>
  static T Error(const LateralIncrement& inc, const T& speed_k, const T& speed_k1,
                 const T& gyro_bias, const T& x_c, const T& lateral_bias, const T& mount_yaw) {
    using std::cos;
    using std::sin;
    const T centripetal = speed_k * (inc.omega_w0_rad_s - gyro_bias * inc.weight_c0) +
                          speed_k1 * (inc.omega_w1_rad_s - gyro_bias * inc.weight_c1);
    const T lateral =
        cos(mount_yaw) * inc.accel_y_mean_m_s2 - sin(mount_yaw) * inc.accel_x_mean_m_s2;
    return lateral - lateral_bias - centripetal - x_c * inc.omega_dot_mean_rad_s2;
  }

  template <typename T>
  bool operator()(const T* speed_k, const T* speed_k1, const T* gyro_bias, const T* x_c,
                  const T* lateral_bias, const T* mount_yaw, T* residual) const {
    using std::sqrt;
    const double ratio =
        inc_.accel_y_mean_variance_m2_s4 > 0 ? sigma2_ / inc_.accel_y_mean_variance_m2_s4 : 1.0;
    const T scale = sqrt(sigma2_ + x_c[0] * x_c[0] * (inc_.omega_dot_variance_rad2_s4 * ratio));
    residual[0] =
        Error(inc_, speed_k[0], speed_k1[0], gyro_bias[0], x_c[0], lateral_bias[0], mount_yaw[0]) /
        scale;
    return true;
  }

  static ceres::CostFunction* Create(const LateralIncrement& inc, double sigma_m_s2) {
    return new ceres::AutoDiffCostFunction<LateralAccelFactor, kResidualSize, kSpeedSize,
                                           kSpeedSize, kGyroBiasSize, kXcSize, kLateralBiasSize,
                                           kMountYawSize>(new LateralAccelFactor(inc, sigma_m_s2));
  }

 private:
  LateralIncrement inc_;
  double sigma2_;
};

}  // namespace navfuse
