#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "factors/bias_random_walk_factor.h"
#include "factors/gps_wander_factor.h"
#include "factors/prior_factor.h"
#include "factors/stationary_heading_factor.h"
#include "factors/zero_velocity_factor.h"
#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

TEST(PriorFactor, ZeroAtMeanAndMahalanobisForCorrelatedCovariance) {
  std::mt19937 rng(21);
  const Eigen::Matrix3d cov = testing::RandomCovariance<3>(&rng, 0.5);
  const Eigen::Vector3d x0(1.0, -2.0, 0.5);
  std::unique_ptr<ceres::CostFunction> f(PriorFactor<3>::Create(x0, cov));
  EXPECT_NEAR(testing::Evaluate(*f, {{1.0, -2.0, 0.5}}).norm(), 0.0, 1e-12);
  const Eigen::Vector3d x(1.3, -2.2, 0.9);
  const Eigen::Vector3d e = x - x0;
  EXPECT_NEAR(testing::Evaluate(*f, {{x[0], x[1], x[2]}}).squaredNorm(), e.dot(cov.inverse() * e),
              1e-9);
  testing::ExpectGradientsMatch(*f, {{x[0], x[1], x[2]}});
}

TEST(PriorFactor, Scalar) {
  std::unique_ptr<ceres::CostFunction> f(PriorFactor<1>::Create(1.0, 0.5));
  EXPECT_NEAR(testing::Evaluate(*f, {{2.0}})[0], 2.0, 1e-12);
  testing::ExpectGradientsMatch(*f, {{1.7}});
}

TEST(ZeroVelocityFactor, WhitenedSpeed) {
  std::unique_ptr<ceres::CostFunction> f(ZeroVelocityFactor::Create(0.01));
  EXPECT_NEAR(testing::Evaluate(*f, {{0.0}})[0], 0.0, 1e-12);
  EXPECT_NEAR(testing::Evaluate(*f, {{0.02}})[0], 2.0, 1e-12);
  testing::ExpectGradientsMatch(*f, {{0.3}});
}

TEST(StationaryHeadingFactor, HeadingHeld) {
  std::unique_ptr<ceres::CostFunction> f(StationaryHeadingFactor::Create(0.001));
  EXPECT_NEAR(testing::Evaluate(*f, {{1.0}, {1.0}})[0], 0.0, 1e-12);
  EXPECT_NEAR(testing::Evaluate(*f, {{1.0}, {1.002}})[0], 2.0, 1e-9);
  testing::ExpectGradientsMatch(*f, {{0.3}, {0.35}});
}

TEST(BiasRandomWalkFactor, SigmaGrowsWithSqrtSpacing) {
  std::unique_ptr<ceres::CostFunction> f(BiasRandomWalkFactor::Create(0.001, 4.0));
  EXPECT_NEAR(testing::Evaluate(*f, {{0.01}, {0.01}})[0], 0.0, 1e-12);
  // sigma = 0.001 * 2 = 0.002: a step of 0.004 is 2 sigma.
  EXPECT_NEAR(testing::Evaluate(*f, {{0.01}, {0.014}})[0], 2.0, 1e-9);
  testing::ExpectGradientsMatch(*f, {{0.01}, {0.02}});
}

}  // namespace
}  // namespace navfuse

namespace navfuse {
namespace {

TEST(GpsWanderFactor, GaussMarkovStep) {
  const double sigma = 2.0, tau = 100.0, spacing = 10.0;
  std::unique_ptr<ceres::CostFunction> f(GpsWanderFactor::Create(sigma, tau, spacing));
  const double phi = std::exp(-spacing / tau);
  // The expected next value gives zero.
  EXPECT_NEAR(testing::Evaluate(*f, {{1.0, -2.0}, {phi, -2.0 * phi}}).norm(), 0.0, 1e-12);
  // A step of one process sigma in east is one whitened unit.
  const double q = sigma * std::sqrt(1 - phi * phi);
  const Eigen::VectorXd r = testing::Evaluate(*f, {{0.0, 0.0}, {q, 0.0}});
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  testing::ExpectGradientsMatch(*f, {{0.5, 0.2}, {0.4, 0.3}});
}

}  // namespace
}  // namespace navfuse
