#include "factors/accel_velocity_factor.h"

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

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
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{5.0}, {5.0 + vdot * dt}, {b_a}, {s_a}, {x_c}, {0.0}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(AccelVelocityFactor, WrongScaleOrLeverArmShows) {
  const AccelIncrement inc = Simulate(0.0, 0.5, 0.0, 1.0, 0.0, 1.0, 0.2, 8);
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.01));
  // x_c wrong by 1 m: residual = -(omega^2 * 1 m * dt) / sigma = -0.25*0.2/0.01 = -5.
  const Eigen::VectorXd r = testing::Evaluate(*f, {{5.0}, {5.0}, {0.0}, {1.0}, {2.0}, {0.0}});
  EXPECT_NEAR(r[0], -5.0, 1e-9);
}

TEST(AccelVelocityFactor, JacobiansMatchNumeric) {
  const AccelIncrement inc = Simulate(0.5, 0.3, 0.02, 1.0, 0.1, 1.0, 0.2, 8);
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.02));
  testing::ExpectGradientsMatch(*f, {{4.0}, {4.2}, {0.05}, {0.97}, {0.8}, {0.0}});
}

// A mount yawed by m: the IMU's x sees cos(m) of the forward and -sin(m) of the lateral
// acceleration (its y: sin(m) and cos(m)) and the gravity of its own pitch.
TEST(AccelVelocityFactor, AMountsYawTakesTheTurnsOutOfAccelX) {
  const double vdot = 0.6, omega = 0.3, speed = 8.0, m = 0.1, dt = 0.2;
  const double lateral = omega * speed, g_pitch = 9.80665 * 0.02;
  AccelIncrement inc;
  inc.accel_dt_m_s = (std::cos(m) * vdot - std::sin(m) * lateral + g_pitch) * dt;
  inc.accel_y_dt_m_s = (std::sin(m) * vdot + std::cos(m) * lateral) * dt;
  inc.gravity_dt_m_s = g_pitch * dt;
  inc.dt_s = dt;
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.01));
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{speed}, {speed + vdot * dt}, {0.0}, {1.0}, {0.0}, {m}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  // Taken as straight ahead, the turn shows: sin(m) omega V dt / sigma.
  const Eigen::VectorXd off =
      testing::Evaluate(*f, {{speed}, {speed + vdot * dt}, {0.0}, {1.0}, {0.0}, {0.0}});
  EXPECT_GT(std::abs(off[0]), 3.0);
  testing::ExpectGradientsMatch(*f, {{speed}, {speed + 0.1}, {0.03}, {1.02}, {0.9}, {0.08}});
}

TEST(AccelVelocityFactor, JacobiansMatchNumericWithTheNoiseInAccel) {
  const AccelIncrement inc{0.35, 0.02, 0.01, 0.2, 0.6};
  std::unique_ptr<ceres::CostFunction> f(AccelVelocityFactor::Create(inc, 0.03));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {1.03}, {0.7}, {0.0}});
}

// Errors in variables: speed changes regressed on an accel whose noise (vibration) is 40% of
// its own spread come out with s_a short by var(noise) / var(A) (1/1.16 here) when the
// residual is whitened by sigma alone; with the accel's share of the noise in the factor
// (all of it here, so whitened by s_a sigma) the estimate is consistent. With half of the
// noise the speed's own (rho 0.5) the plain form is short again and rho 0.5 consistent.
TEST(AccelVelocityFactor, NoisyAccelDoesNotShrinkTheScale) {
  const double s_a = 1.02, sd_a = 0.5, sd_noise = 0.2, dt = 0.2;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<AccelIncrement> incs;
  std::vector<double> dv;
  for (int i = 0; i < 4000; ++i) {
    const double a = sd_a * normal(rng);
    dv.push_back(s_a * a * dt);
    incs.push_back({(a + sd_noise * normal(rng)) * dt, 0.0, 0.0, dt, 0.0});
  }
  auto solve = [&](double rho) {
    double scale = 1.0, ba = 0.0, xc = 0.0, yaw = 0.0;
    std::vector<double> v0(incs.size(), 0.0), v1(dv);  // the speed changes known
    ceres::Problem problem;
    for (size_t i = 0; i < incs.size(); ++i) {
      AccelIncrement inc = incs[i];
      inc.accel_noise_fraction = rho;
      problem.AddResidualBlock(AccelVelocityFactor::Create(inc, s_a * sd_noise * dt), nullptr,
                               &v0[i], &v1[i], &ba, &scale, &xc, &yaw);
      problem.SetParameterBlockConstant(&v0[i]);
      problem.SetParameterBlockConstant(&v1[i]);
    }
    problem.SetParameterBlockConstant(&ba);
    problem.SetParameterBlockConstant(&xc);
    problem.SetParameterBlockConstant(&yaw);
    ceres::Solver::Options options;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return scale;
  };
  const double attenuation = sd_a * sd_a / (sd_a * sd_a + sd_noise * sd_noise);
  EXPECT_NEAR(solve(0.0), s_a * attenuation, 0.02);  // 0.88
  EXPECT_NEAR(solve(1.0), s_a, 0.02);
  // Half the noise in the speed change itself: the factor's sigma covers both.
  for (double& d : dv) d += s_a * sd_noise * dt * normal(rng);
  EXPECT_LT(solve(0.0), s_a - 0.05);
  EXPECT_NEAR(solve(0.5), s_a, 0.02);
}

}  // namespace
}  // namespace navfuse
