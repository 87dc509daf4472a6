#include "factors/whitening.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

TEST(Whitening, SquareRootInformationGivesMahalanobisForCorrelatedCovariance) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d cov = testing::RandomCovariance<3>(&rng, 0.7);
    ASSERT_GT(std::abs(cov(0, 1)), 1e-3);  // really non-diagonal
    const Eigen::Matrix3d s = SqrtInformation<3>(cov);
    EXPECT_LT((s.transpose() * s - cov.inverse()).norm(), 1e-9 * cov.inverse().norm());
    const Eigen::Vector3d e = Eigen::Vector3d::Random();
    EXPECT_NEAR((s * e).squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
  }
}

TEST(Whitening, LowerFactorOfInformationWouldBeWrong) {
  // Guards against the pose-graph-example mistake: L of the information, left-multiplied.
  Eigen::Matrix2d cov;
  cov << 4.0, 1.5, 1.5, 1.0;
  const Eigen::Matrix2d wrong = cov.inverse().llt().matrixL();
  const Eigen::Vector2d e(1.0, -2.0);
  EXPECT_GT(std::abs((wrong * e).squaredNorm() - e.dot(cov.inverse() * e)), 0.1);
  EXPECT_NEAR((SqrtInformation<2>(cov) * e).squaredNorm(), e.dot(cov.inverse() * e), 1e-12);
}

}  // namespace
}  // namespace navfuse
