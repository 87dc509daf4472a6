#include "factors/gps_position_factor.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

TEST(GpsPositionFactor, ZeroAtInterpolatedPositionWithTimeOffset) {
  // Knots at t=10.0 and 10.2, moving 2 m east. A fix received at 10.35 with tau = 0.2 was taken
  // at 10.15 on the IMU clock: 3/4 of the way.
  const Eigen::Vector2d z(1.5, 5.0);
  std::unique_ptr<ceres::CostFunction> f(
      GpsPositionFactor::Create(z, 10.35, 10.0, 0.2, 0.25, Eigen::Matrix2d::Identity()));
  // Wander: 0.75 w_i + 0.25 w_i1 = (0.5, -1): the fix is that far off the true position.
  const Eigen::Vector2d zw = z + Eigen::Vector2d(0.5, -1.0);
  std::unique_ptr<ceres::CostFunction> fw(
      GpsPositionFactor::Create(zw, 10.35, 10.0, 0.2, 0.25, Eigen::Matrix2d::Identity()));
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{0.0, 5.0}, {2.0, 5.0}, {0.2}, {0.0, 0.0}, {0.0, 0.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
  const Eigen::VectorXd rw =
      testing::Evaluate(*fw, {{0.0, 5.0}, {2.0, 5.0}, {0.2}, {0.5, -1.0}, {0.5, -1.0}});
  EXPECT_NEAR(rw.norm(), 0.0, 1e-12);
  const Eigen::VectorXd rw2 =
      testing::Evaluate(*fw, {{0.0, 5.0}, {2.0, 5.0}, {0.2}, {0.0, -2.0}, {2.0, 2.0}});
  EXPECT_NEAR(rw2.norm(), 0.0, 1e-12);
}

TEST(GpsPositionFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(11);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 2.5);
  const Eigen::Vector2d z(3.0, -1.0);
  std::unique_ptr<ceres::CostFunction> f(GpsPositionFactor::Create(z, 10.1, 10.0, 0.2, 0.5, cov));
  // Midpoint of the knots is (1, 1): error (1,1) - z.
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{0.0, 0.0}, {2.0, 2.0}, {0.0}, {0.0, 0.0}, {0.0, 0.0}});
  const Eigen::Vector2d e = Eigen::Vector2d(1.0, 1.0) - z;
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(GpsPositionFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(12);
  std::unique_ptr<ceres::CostFunction> f(GpsPositionFactor::Create(
      Eigen::Vector2d(1.0, 2.0), 10.13, 10.0, 0.2, 0.3, testing::RandomCovariance<2>(&rng, 3.0)));
  testing::ExpectGradientsMatch(*f, {{0.3, 1.5}, {2.2, 2.9}, {0.05}, {0.4, -0.3}, {1.0, 0.2}});
}

}  // namespace
}  // namespace navfuse
