#include "factors/lateral_accel_factor.h"

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

// n samples over one interval with V and omega changing linearly.
LateralIncrement Simulate(double v0, double v1, double w_start, double w_end, double b_g,
                          double x_c, double b_y, int n) {
  LateralIncrement inc{};
  inc.weight_c0 = inc.weight_c1 = 0;
  const double dt = 0.2;
  const double wdot = (w_end - w_start) / dt;
  for (int i = 0; i < n; ++i) {
    const double alpha = (i + 0.5) / n;
    const double w = w_start + alpha * (w_end - w_start);
    const double v = (1 - alpha) * v0 + alpha * v1;
    const double a_y = w * v + wdot * x_c + b_y;
    const double w_meas = w + b_g;
    inc.accel_y_mean_m_s2 += a_y / n;
    inc.omega_w0_rad_s += w_meas * (1 - alpha) / n;
    inc.omega_w1_rad_s += w_meas * alpha / n;
    inc.weight_c0 += (1 - alpha) / n;
    inc.weight_c1 += alpha / n;
    inc.omega_dot_mean_rad_s2 += wdot / n;
  }
  return inc;
}

TEST(LateralAccelFactor, ZeroAtConsistentState) {
  const LateralIncrement inc = Simulate(8.0, 8.5, 0.1, 0.3, 0.004, 1.3, 0.05, 8);
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.1));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{8.0}, {8.5}, {0.004}, {1.3}, {0.05}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(LateralAccelFactor, LeverArmSeenThroughYawAcceleration) {
  const LateralIncrement inc = Simulate(8.0, 8.0, 0.0, 0.2, 0.0, 1.0, 0.0, 8);  // wdot = 1
  const double sigma = 0.1;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, sigma));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{8.0}, {8.0}, {0.0}, {0.0}, {0.0}});
  EXPECT_NEAR(r[0], 1.0 * 1.0 / sigma, 1e-9);  // the missing wdot * x_c, whitened
}

TEST(LateralAccelFactor, JacobiansMatchNumeric) {
  const LateralIncrement inc = Simulate(6.0, 6.4, 0.2, -0.1, 0.01, 1.0, 0.1, 8);
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.2));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {0.7}, {0.08}});
}

TEST(LateralAccelFactor, JacobiansMatchNumericWithYawAccelNoise) {
  LateralIncrement inc = Simulate(6.0, 6.4, 0.2, -0.1, 0.01, 1.0, 0.1, 8);
  inc.omega_dot_variance_rad2_s4 = 0.02;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.2));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {0.7}, {0.08}});
}

// Errors in variables: x_c regressed on a yaw acceleration with noise of 70% of its own spread
// comes out short by var(noise) / var(measured) (a third here) in the plain form; with the
// noise variance in the factor the estimate is consistent.
TEST(LateralAccelFactor, NoisyYawAccelerationDoesNotShrinkTheLeverArm) {
  const double x_c = 1.2, sd_wdot = 0.1, sd_noise = 0.07, sd_ay = 0.05;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<LateralIncrement> incs;
  for (int i = 0; i < 4000; ++i) {
    const double wdot = sd_wdot * normal(rng);
    LateralIncrement inc{};
    inc.weight_c0 = inc.weight_c1 = 0.5;
    inc.accel_y_mean_m_s2 = x_c * wdot + sd_ay * normal(rng);
    inc.omega_dot_mean_rad_s2 = wdot + sd_noise * normal(rng);
    incs.push_back(inc);
  }
  auto solve = [&](bool with_noise) {
    double v0 = 0, v1 = 0, bg = 0, by = 0, xc = 1.0;
    ceres::Problem problem;
    for (LateralIncrement inc : incs) {
      inc.omega_dot_variance_rad2_s4 = with_noise ? sd_noise * sd_noise : 0.0;
      problem.AddResidualBlock(LateralAccelFactor::Create(inc, sd_ay), nullptr, &v0, &v1, &bg, &xc,
                               &by);
    }
    for (double* b : {&v0, &v1, &bg, &by}) problem.SetParameterBlockConstant(b);
    ceres::Solver::Options options;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return xc;
  };
  const double attenuation = sd_wdot * sd_wdot / (sd_wdot * sd_wdot + sd_noise * sd_noise);
  EXPECT_NEAR(solve(false), x_c * attenuation, 0.05);  // 0.81: the plain form is short
  EXPECT_NEAR(solve(true), x_c, 0.05);
}

}  // namespace
}  // namespace navfuse
