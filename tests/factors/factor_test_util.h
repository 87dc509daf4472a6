// Checks every factor test runs: evaluate a cost function, compare its Jacobians with numeric
// differences (ceres::GradientChecker), and random non-diagonal covariances for whitening.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <memory>
#include <random>
#include <vector>

namespace navfuse::testing {

// Parameter blocks as vectors; Evaluate returns the residual vector.
inline Eigen::VectorXd Evaluate(const ceres::CostFunction& f,
                                const std::vector<std::vector<double>>& blocks) {
  // A wrong block count or size would read past the vectors: fail instead.
  bool layout_ok = f.parameter_block_sizes().size() == blocks.size();
  for (size_t i = 0; layout_ok && i < blocks.size(); ++i)
    layout_ok = static_cast<size_t>(f.parameter_block_sizes()[i]) == blocks[i].size();
  EXPECT_TRUE(layout_ok) << "parameter blocks do not match the cost function's layout";
  if (!layout_ok) return Eigen::VectorXd::Constant(f.num_residuals(), 1e300);
  std::vector<const double*> ptrs;
  for (const auto& b : blocks) ptrs.push_back(b.data());
  Eigen::VectorXd r(f.num_residuals());
  EXPECT_TRUE(f.Evaluate(ptrs.data(), r.data(), nullptr));
  return r;
}

inline void ExpectGradientsMatch(const ceres::CostFunction& f,
                                 const std::vector<std::vector<double>>& blocks,
                                 double relative_precision = 1e-7) {
  ASSERT_EQ(f.parameter_block_sizes().size(), blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i)
    ASSERT_EQ(static_cast<size_t>(f.parameter_block_sizes()[i]), blocks[i].size());
  std::vector<const double*> ptrs;
  for (const auto& b : blocks) ptrs.push_back(b.data());
  ceres::NumericDiffOptions numeric_options;
  ceres::GradientChecker checker(
      &f, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric_options);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(ptrs.data(), relative_precision, &results)) << results.error_log;
}

// A random symmetric positive-definite matrix with correlation (not diagonal).
template <int N>
Eigen::Matrix<double, N, N> RandomCovariance(std::mt19937* rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, N, N> a;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) a(r, c) = n(*rng);
  Eigen::Matrix<double, N, N> cov =
      a * a.transpose() + 0.2 * Eigen::Matrix<double, N, N>::Identity();
  return scale * scale * cov;
}

}  // namespace navfuse::testing
