#include "factors/lateral_accel_factor.h"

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
  const Eigen::VectorXd r = testing::Evaluate(*f, {{8.0}, {8.5}, {0.004}, {1.3}, {0.05}, {0.0}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(LateralAccelFactor, LeverArmSeenThroughYawAcceleration) {
  const LateralIncrement inc = Simulate(8.0, 8.0, 0.0, 0.2, 0.0, 1.0, 0.0, 8);  // wdot = 1
  const double sigma = 0.1;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, sigma));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{8.0}, {8.0}, {0.0}, {0.0}, {0.0}, {0.0}});
  EXPECT_NEAR(r[0], 1.0 * 1.0 / sigma, 1e-9);  // the missing wdot * x_c, whitened
}

// A mount yawed by m: its y sees cos(m) of the lateral and sin(m) of the forward acceleration.
TEST(LateralAccelFactor, AMountsYawTakesTheForwardAccelerationOutOfAccelY) {
  LateralIncrement inc = Simulate(8.0, 8.0, 0.2, 0.2, 0.0, 1.0, 0.0, 8);  // 1.6 m/s^2 lateral
  const double m = 0.1, forward = 1.5, lateral = inc.accel_y_mean_m_s2;
  inc.accel_y_mean_m_s2 = std::cos(m) * lateral + std::sin(m) * forward;
  inc.accel_x_mean_m_s2 = std::cos(m) * forward - std::sin(m) * lateral;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.05));
  EXPECT_NEAR(testing::Evaluate(*f, {{8.0}, {8.0}, {0.0}, {1.0}, {0.0}, {m}})[0], 0.0, 1e-12);
  EXPECT_GT(std::abs(testing::Evaluate(*f, {{8.0}, {8.0}, {0.0}, {1.0}, {0.0}, {0.0}})[0]), 2.0);
  testing::ExpectGradientsMatch(*f, {{8.1}, {7.9}, {0.01}, {0.9}, {0.03}, {0.07}});
}

TEST(LateralAccelFactor, JacobiansMatchNumeric) {
  const LateralIncrement inc = Simulate(6.0, 6.4, 0.2, -0.1, 0.01, 1.0, 0.1, 8);
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.2));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {0.7}, {0.08}, {0.0}});
}

TEST(LateralAccelFactor, JacobiansMatchNumericWithYawAccelNoise) {
  LateralIncrement inc = Simulate(6.0, 6.4, 0.2, -0.1, 0.01, 1.0, 0.1, 8);
  inc.omega_dot_variance_rad2_s4 = 0.02;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.2));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {0.7}, {0.08}, {0.0}});
}

TEST(LateralAccelFactor, JacobiansMatchNumericWithBothNoiseVariances) {
  LateralIncrement inc = Simulate(6.0, 6.4, 0.2, -0.1, 0.01, 1.0, 0.1, 8);
  inc.omega_dot_variance_rad2_s4 = 0.02;
  inc.accel_y_mean_variance_m2_s4 = 0.01;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, 0.2));
  testing::ExpectGradientsMatch(*f, {{6.1}, {6.3}, {0.02}, {0.7}, {0.08}, {0.0}});
}

// The knot's own a_y variance sets the ratio, sigma only the weight: sigma(1 + x_c^2 s_w^2/v).
TEST(LateralAccelFactor, SampleVarianceSetsTheRatioSigmaTheWeight) {
  LateralIncrement inc = Simulate(8.0, 8.0, 0.0, 0.2, 0.0, 1.0, 0.0, 8);  // wdot = 1
  inc.omega_dot_variance_rad2_s4 = 0.03;
  inc.accel_y_mean_variance_m2_s4 = 0.01;
  const double sigma = 0.2, x_c = 0.5;
  std::unique_ptr<ceres::CostFunction> f(LateralAccelFactor::Create(inc, sigma));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{8.0}, {8.0}, {0.0}, {x_c}, {0.0}, {0.0}});
  const double scale = sigma * std::sqrt(1.0 + x_c * x_c * 0.03 / 0.01);
  EXPECT_NEAR(r[0], (1.0 - x_c) / scale, 1e-12);
}

// x_c regressed on a measured yaw acceleration: a_y = x_c wdot + noise (sd_ay), the regressor
// wdot + noise (sd_noise), over 4000 intervals with the speeds, gyro bias and lateral bias
// held; the factor given sigma and the two noise variances.
constexpr double kXc = 1.2, kSdWdot = 0.1, kSdNoise = 0.07, kSdAy = 0.05;
std::vector<LateralIncrement> Regression(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<LateralIncrement> incs;
  for (int i = 0; i < 4000; ++i) {
    const double wdot = kSdWdot * normal(rng);
    LateralIncrement inc{};
    inc.weight_c0 = inc.weight_c1 = 0.5;
    inc.accel_y_mean_m_s2 = kXc * wdot + kSdAy * normal(rng);
    inc.omega_dot_mean_rad_s2 = wdot + kSdNoise * normal(rng);
    incs.push_back(inc);
  }
  return incs;
}
double FittedXc(std::vector<LateralIncrement> incs, double sigma, double wdot_variance,
                double ay_variance) {
  double v0 = 0, v1 = 0, bg = 0, by = 0, xc = 1.0, yaw = 0;
  ceres::Problem problem;
  for (LateralIncrement& inc : incs) {
    inc.omega_dot_variance_rad2_s4 = wdot_variance;
    inc.accel_y_mean_variance_m2_s4 = ay_variance;
    problem.AddResidualBlock(LateralAccelFactor::Create(inc, sigma), nullptr, &v0, &v1, &bg, &xc,
                             &by, &yaw);
  }
  for (double* b : {&v0, &v1, &bg, &by, &yaw}) problem.SetParameterBlockConstant(b);
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return xc;
}

// Errors in variables: with yaw-acceleration noise of 70% of its own spread, x_c comes out
// short by var(noise) / var(measured) (a third here) in the plain form; with the noise
// variance in the factor the estimate is consistent.
TEST(LateralAccelFactor, NoisyYawAccelerationDoesNotShrinkTheLeverArm) {
  const std::vector<LateralIncrement> incs = Regression(7);
  const double attenuation = kSdWdot * kSdWdot / (kSdWdot * kSdWdot + kSdNoise * kSdNoise);
  EXPECT_NEAR(FittedXc(incs, kSdAy, 0.0, 0.0), kXc * attenuation, 0.05);  // 0.81: short
  EXPECT_NEAR(FittedXc(incs, kSdAy, kSdNoise * kSdNoise, 0.0), kXc, 0.05);
}

// The same data weighed with sigma three times the a_y noise (the smoother's lateral density
// is a floor on quiet drives and carries slow errors on real ones): with sigma's ratio the
// correction is a ninth as strong and x_c is short again; with the samples' variance v in
// the factor the estimate stays consistent.
TEST(LateralAccelFactor, SigmaAboveTheNoiseKeepsTheLeverArmWithTheSampleVariance) {
  const std::vector<LateralIncrement> incs = Regression(11);
  const double wdot_variance = kSdNoise * kSdNoise;
  EXPECT_LT(FittedXc(incs, 3.0 * kSdAy, wdot_variance, 0.0), kXc - 0.1);
  EXPECT_NEAR(FittedXc(incs, 3.0 * kSdAy, wdot_variance, kSdAy * kSdAy), kXc, 0.05);
}

}  // namespace
}  // namespace navfuse
