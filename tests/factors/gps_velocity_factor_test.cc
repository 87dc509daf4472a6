#include "factors/gps_velocity_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector2d Velocity(double speed_m_s, double course_rad) {
  return speed_m_s * Eigen::Vector2d(std::sin(course_rad), std::cos(course_rad));
}

TEST(GpsVelocityFactor, ZeroAtInterpolatedVelocityWithTimeOffset) {
  // Knots at t=10.0 and 10.2: 8 -> 10 m/s, heading 30 -> 40 deg. A fix received at 10.35 with
  // tau = 0.2 was taken at 10.15 on the IMU clock: 3/4 of the way, 9.5 m/s at 37.5 deg.
  std::unique_ptr<ceres::CostFunction> f(GpsVelocityFactor::Create(
      Velocity(9.5, 37.5 * kDeg), 10.35, 10.0, 0.2, Eigen::Matrix2d::Identity() * 0.01));
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{30 * kDeg}, {40 * kDeg}, {8.0}, {10.0}, {0.2}, {0.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
  // Without the offset the same fix falls past the second knot (alpha 1.75): not consistent.
  const Eigen::VectorXd r0 =
      testing::Evaluate(*f, {{30 * kDeg}, {40 * kDeg}, {8.0}, {10.0}, {0.0}, {0.0}});
  EXPECT_GT(r0.norm(), 10.0);
}

TEST(GpsVelocityFactor, HeadingUnwrappedAcrossNorthMatchesCourse) {
  // Heading runs 359 -> 361 deg (unwrapped); the receiver says course 0.5 deg.
  std::unique_ptr<ceres::CostFunction> f(GpsVelocityFactor::Create(
      Velocity(5.0, 0.5 * kDeg), 0.15, 0.0, 0.2, Eigen::Matrix2d::Identity() * 0.01));
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{359 * kDeg}, {361 * kDeg}, {5.0}, {5.0}, {0.0}, {0.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-9);
}

TEST(GpsVelocityFactor, AntennaAheadOfTheAxleMovesSidewaysInTurns) {
  // A right turn at 0.5 rad/s, 10 m/s heading north: an antenna 1.5 m ahead moves at
  // (0.75, 10) m/s, its course 4.3 deg right of the heading.
  const double w = 0.5, dt = 0.2;
  const double h0 = -0.5 * w * dt, h1 = 0.5 * w * dt;  // 0 at the midpoint
  std::unique_ptr<ceres::CostFunction> f(GpsVelocityFactor::Create(
      Eigen::Vector2d(0.75, 10.0), 0.1, 0.0, dt, Eigen::Matrix2d::Identity() * 0.01));
  EXPECT_NEAR(testing::Evaluate(*f, {{h0}, {h1}, {10.0}, {10.0}, {0.0}, {1.5}}).norm(), 0.0, 1e-12);
  EXPECT_NEAR(testing::Evaluate(*f, {{h0}, {h1}, {10.0}, {10.0}, {0.0}, {0.0}}).norm(), 7.5, 1e-9);
}

TEST(GpsVelocityFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(21);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 0.2);
  const Eigen::Vector2d z(3.0, -1.0);
  std::unique_ptr<ceres::CostFunction> f(GpsVelocityFactor::Create(z, 0.1, 0.0, 0.2, cov));
  // Midpoint of the knots: 6 m/s at 90 deg, (6, 0) m/s; turning right at 20 deg / 0.2 s with
  // the antenna 1 m ahead: sideways (0, -omega) m/s.
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{80 * kDeg}, {100 * kDeg}, {5.0}, {7.0}, {0.0}, {1.0}});
  const Eigen::Vector2d e = Velocity(6.0, 90 * kDeg) + Eigen::Vector2d(0.0, -20 * kDeg / 0.2) - z;
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(GpsVelocityFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(22);
  std::unique_ptr<ceres::CostFunction> f(GpsVelocityFactor::Create(
      Eigen::Vector2d(4.0, 7.0), 10.13, 10.0, 0.2, testing::RandomCovariance<2>(&rng, 0.3)));
  testing::ExpectGradientsMatch(*f, {{0.5}, {0.62}, {8.1}, {8.6}, {0.05}, {1.4}});
}

}  // namespace
}  // namespace navfuse
