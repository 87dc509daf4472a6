#include "factors/accel_velocity_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

// Integrates the planar model for one interval: accel x as the simulator writes it.
AccelIncrement Simulate(double vdot, double omega, double pitch, double s_a, double b_a, double x_c,
                        double dt, int n) {
  AccelIncrement inc;
  const double g = 9.80665;
  for (int i = 0; i < n; ++i) {
    const double h = dt / n;
    // s_a a_x = vdot + b_a - omega^2 x_c + g sin(theta)
    const double a_x = (vdot + b_a - omega * omega * x_c + g * std::sin(pitch)) / s_a;
    inc.accel_dt_m_s += a_x * h;
    inc.omega_sq_dt_rad2_s += omega * omega * h;
    inc.gravity_dt_m_s += g * std::sin(pitch) * h;
    inc.dt_s += h;
  }
  return inc;
}

TEST(AccelVelocityFactor, ZeroAtConsistentState) {
  const double vdot = 0.8, s_a = 1.03, b_a = 0.12, x_c = 1.4, dt = 0.2;
  const AccelIncrement inc = Simulate(vdot, 0.4, 0.03, s_a, b_a, x_c, dt, 8);
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.01));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{5.0}, {5.0 + vdot * dt}, {b_a}, {s_a}, {x_c}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(AccelVelocityFactor, WrongScaleOrLeverArmShows) {
  const AccelIncrement inc = Simulate(0.0, 0.5, 0.0, 1.0, 0.0, 1.0, 0.2, 8);
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.01));
  // x_c wrong by 1 m: residual = -(omega^2 * 1 m * dt) / sigma = -0.25*0.2/0.01 = -5.
  const Eigen::VectorXd r = testing::Evaluate(*f, {{5.0}, {5.0}, {0.0}, {1.0}, {2.0}});
  EXPECT_NEAR(r[0], -5.0, 1e-9);
}

TEST(AccelVelocityFactor, JacobiansMatchNumeric) {
  const AccelIncrement inc = Simulate(0.5, 0.3, 0.02, 1.0, 0.1, 1.0, 0.2, 8);
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.02));
  testing::ExpectGradientsMatch(*f, {{4.0}, {4.2}, {0.05}, {0.97}, {0.8}});
}

}  // namespace
}  // namespace navfuse
