#include "factors/gyro_integration_factor.h"

#include <gtest/gtest.h>

#include <memory>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

TEST(GyroIntegrationFactor, ZeroAtConsistentState) {
  const double bias = 0.01, dt = 0.2, rate = 0.3;
  const double measured = (rate + bias) * dt;  // what a biased gyro integrates
  std::unique_ptr<ceres::CostFunction> f(GyroIntegrationFactor::Create(measured, dt, 0.001));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{1.0}, {1.0 + rate * dt}, {bias}});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
}

TEST(GyroIntegrationFactor, WhitenedBySigma) {
  const double sigma = 0.002;
  std::unique_ptr<ceres::CostFunction> f(GyroIntegrationFactor::Create(0.05, 0.2, sigma));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{0.0}, {0.05 + 0.003}, {0.0}});
  EXPECT_NEAR(r.squaredNorm(), 0.003 * 0.003 / (sigma * sigma), 1e-9);
}

TEST(GyroIntegrationFactor, JacobiansMatchNumeric) {
  std::unique_ptr<ceres::CostFunction> f(GyroIntegrationFactor::Create(0.07, 0.2, 0.003));
  testing::ExpectGradientsMatch(*f, {{0.4}, {0.5}, {-0.02}});
}

}  // namespace
}  // namespace navfuse
