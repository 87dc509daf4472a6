#include "factors/kinematics_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

TEST(KinematicsFactor, ZeroAtConsistentStateAndHeadingConvention) {
  // Heading 90 deg (east) at 10 m/s for 0.2 s: 2 m east, nothing north.
  const double psi = M_PI / 2;
  std::unique_ptr<ceres::CostFunction> f(
      KinematicsFactor::Create(0.2, Eigen::Matrix2d::Identity()));
  Eigen::VectorXd r =
      testing::Evaluate(*f, {{10.0, 20.0}, {12.0, 20.0}, {psi}, {psi}, {10.0}, {10.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
  // Heading 0 (north): all north.
  r = testing::Evaluate(*f, {{0.0, 0.0}, {0.0, 2.0}, {0.0}, {0.0}, {10.0}, {10.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
}

TEST(KinematicsFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(7);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 0.05);
  std::unique_ptr<ceres::CostFunction> f(KinematicsFactor::Create(0.2, cov));
  const Eigen::Vector2d e(0.03, -0.07);  // position error against the consistent end point
  const Eigen::VectorXd r =
      testing::Evaluate(*f, {{0.0, 0.0}, {e.x(), 2.0 + e.y()}, {0.0}, {0.0}, {10.0}, {10.0}});
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(KinematicsFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(8);
  std::unique_ptr<ceres::CostFunction> f(
      KinematicsFactor::Create(0.2, testing::RandomCovariance<2>(&rng, 0.1)));
  testing::ExpectGradientsMatch(*f, {{1.0, 2.0}, {2.1, 3.3}, {0.7}, {0.75}, {9.0}, {9.3}});
}

}  // namespace
}  // namespace navfuse
