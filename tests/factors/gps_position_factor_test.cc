#include "factors/gps_position_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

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
  // Heading east (90 deg), antenna over the axle.
  const double east = M_PI / 2;
  const Eigen::VectorXd r = testing::Evaluate(
      *f, {{0.0, 5.0}, {2.0, 5.0}, {east}, {east}, {0.2}, {0.0}, {0.0, 0.0}, {0.0, 0.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
  const Eigen::VectorXd rw = testing::Evaluate(
      *fw, {{0.0, 5.0}, {2.0, 5.0}, {east}, {east}, {0.2}, {0.0}, {0.5, -1.0}, {0.5, -1.0}});
  EXPECT_NEAR(rw.norm(), 0.0, 1e-12);
  const Eigen::VectorXd rw2 = testing::Evaluate(
      *fw, {{0.0, 5.0}, {2.0, 5.0}, {east}, {east}, {0.2}, {0.0}, {0.0, -2.0}, {2.0, 2.0}});
  EXPECT_NEAR(rw2.norm(), 0.0, 1e-12);
}

TEST(GpsPositionFactor, ZeroAtTheAntennaAheadOfTheAxle) {
  // Axle at (10, 20), the
  // heading turning 40 -> 50 deg: at alpha 0.5, 45 deg. An antenna 1.5 m
  // ahead is at (10, 20) + 1.5 (sin 45, cos 45).
  const double h = 45 * M_PI / 180;
  const Eigen::Vector2d z =
      Eigen::Vector2d(10, 20) + 1.5 * Eigen::Vector2d(std::sin(h), std::cos(h));
  std::unique_ptr<ceres::CostFunction> f(
      GpsPositionFactor::Create(z, 0.1, 0.0, 0.2, 0.0, Eigen::Matrix2d::Identity() * 0.25));
  // Knots around the fix; the antenna's distance ahead of the axle is the sixth block.
  auto at = [&](double antenna_x_m) {
    return testing::Evaluate(*f, {{9.0, 19.0},
                                  {11.0, 21.0},
                                  {h - 5 * M_PI / 180},
                                  {h + 5 * M_PI / 180},
                                  {0.0},
                                  {antenna_x_m},
                                  {0.0, 0.0},
                                  {0.0, 0.0}});
  };
  EXPECT_NEAR(at(1.5).norm(), 0.0, 1e-12);
  // With the antenna taken to be over the axle, the fix is 1.5 m off: 3 sigma.
  EXPECT_NEAR(at(0.0).norm(), 3.0, 1e-9);
}

TEST(GpsPositionFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(11);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 2.5);
  const Eigen::Vector2d z(3.0, -1.0);
  std::unique_ptr<ceres::CostFunction> f(GpsPositionFactor::Create(z, 10.1, 10.0, 0.2, 0.5, cov));
  // Midpoint of the knots is (1, 1), the antenna 0.5 m ahead of it heading north: (1, 1.5).
  const Eigen::VectorXd r = testing::Evaluate(
      *f, {{0.0, 0.0}, {2.0, 2.0}, {0.0}, {0.0}, {0.0}, {0.5}, {0.0, 0.0}, {0.0, 0.0}});
  const Eigen::Vector2d e = Eigen::Vector2d(1.0, 1.5) - z;
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(GpsPositionFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(12);
  std::unique_ptr<ceres::CostFunction> f(GpsPositionFactor::Create(
      Eigen::Vector2d(1.0, 2.0), 10.13, 10.0, 0.2, 0.3, testing::RandomCovariance<2>(&rng, 3.0)));
  testing::ExpectGradientsMatch(
      *f, {{0.3, 1.5}, {2.2, 2.9}, {0.7}, {0.9}, {0.05}, {1.3}, {0.4, -0.3}, {1.0, 0.2}});
}

}  // namespace
}  // namespace navfuse
