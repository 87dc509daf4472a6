// AccelVelocityFactor: forward speed between two knots from accel x integrated over the IMU
// samples between them (DESIGN.md, the planar vehicle model):
//
//   V_{k+1} - V_k = s_a * (cos(m) A + sin(m) A_y) - b_a * dt + x_c * W2 - cos(m) G
//   r = (V_{k+1} - V_k - (that)) / sigma
//
// A  = sum_i a_x,i dt_i            (m/s; specific force along the IMU's x)
// A_y = sum_i a_y,i dt_i           (m/s; along its y, gravity from roll removed where known)
// W2 = sum_i omega_z,i^2 dt_i      (rad^2/s; the centripetal term of the IMU being x_c ahead)
// G  = sum_i g sin(theta_i) dt_i   (m/s; gravity along x, theta pitch nose-up positive)
// s_a: accel ("velocity") scale, b_a: accel x bias (m/s^2, after scaling), x_c: IMU ahead of
// the rear axle (m), m: the mount's yaw, the IMU's x axis left of the car's forward (rad), so
// that the car's forward specific force is cos(m) a_x + sin(m) a_y: a dashboard mount a few
// degrees off turns the lateral acceleration of every turn into accel x (0.1 of it at 6 deg).
// sigma: velocity random walk * sqrt(dt), m/s.
// Much of the noise is accel x's own (vibration), which s_a scales with A: regressed on a noisy
// A, s_a comes out short by var(noise) / var(A) (errors in variables; on simulated 40-minute
// drives with long straights at 15 m/s, by 0.5% on average). With rho the share of sigma^2
// that is A's own noise (accel_noise_fraction, from the samples' scatter), the residual is
// whitened by sigma sqrt(1 - rho + rho s_a^2): the least-squares profile with the true A a
// latent variable (the Deming form), which is consistent. rho = 0 is the plain form, rho = 1
// whitening by s_a sigma.
// Blocks: speed_k [1], speed_k1 [1], accel_bias [1], velocity_scale [1], x_c [1], mount_yaw [1].
// Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <cmath>

namespace navfuse {

struct AccelIncrement {
  double accel_dt_m_s = 0;        // A
  double omega_sq_dt_rad2_s = 0;  // W2
  double gravity_dt_m_s = 0;      // G
  double dt_s = 0;
  double accel_noise_fraction = 0;  // rho, in [0, 1]
  double accel_y_dt_m_s = 0;        // A_y
};

class AccelVelocityFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kSpeedSize = 1;
  static constexpr int kAccelBiasSize = 1;
  static constexpr int kVelocityScaleSize = 1;
  static constexpr int kXcSize = 1;
  static constexpr int kMountYawSize = 1;

  AccelVelocityFactor(const AccelIncrement& inc, double sigma_m_s)
      : inc_(inc), inv_sigma_(1.0 / sigma_m_s) {}

  template <typename T>
  bool operator()(const T* speed_k, const T* speed_k1, const T* accel_bias, const T* velocity_scale,
                  const T* x_c, const T* mount_yaw, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(mount_yaw[0]), s = sin(mount_yaw[0]);
    const T forward = c * inc_.accel_dt_m_s + s * inc_.accel_y_dt_m_s;
    const T predicted = velocity_scale[0] * forward - accel_bias[0] * inc_.dt_s +
                        x_c[0] * inc_.omega_sq_dt_rad2_s - c * inc_.gravity_dt_m_s;
    residual[0] = (speed_k1[0] - speed_k[0] - predicted) * inv_sigma_;
    const double rho = inc_.accel_noise_fraction;
    if (rho > 0) {
      using std::sqrt;
      residual[0] /= sqrt((1.0 - rho) + rho * velocity_scale[0] * velocity_scale[0]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const AccelIncrement& inc, double sigma_m_s) {
    return new ceres::AutoDiffCostFunction<AccelVelocityFactor, kResidualSize, kSpeedSize,
                                           kSpeedSize, kAccelBiasSize, kVelocityScaleSize, kXcSize,
                                           kMountYawSize>(new AccelVelocityFactor(inc, sigma_m_s));
  }

 private:
  AccelIncrement inc_;
  double inv_sigma_;
};

}  // namespace navfuse
