#include "estimator/smoother/selected_inverse.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace navfuse::smoother {
namespace {

// A banded SPD matrix with a few dense rows and columns at the front (the smoother's shape:
// knots in a chain, global blocks seen by every factor), as J^T J of a random sparse J.
Eigen::SparseMatrix<double> ChainWithGlobals(int n, int globals, double scale_last) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  int row = 0;
  for (int k = 0; k + 1 < n; ++k, ++row) {
    t.emplace_back(row, k, normal(rng));
    t.emplace_back(row, k + 1, normal(rng));
    t.emplace_back(row, k % globals, 0.3 * normal(rng));
  }
  for (int k = 0; k < n; ++k, ++row) t.emplace_back(row, k, k == n - 1 ? scale_last : 0.5);
  Eigen::SparseMatrix<double> j(row, n);
  j.setFromTriplets(t.begin(), t.end());
  return Eigen::SparseMatrix<double>(j.transpose() * j);
}

TEST(SelectedInverse, MatchesTheDenseInverseOnThePattern) {
  const Eigen::SparseMatrix<double> h = ChainWithGlobals(60, 4, 0.5);
  const Eigen::MatrixXd inv = Eigen::MatrixXd(h).inverse();
  SelectedInverse s;
  ASSERT_TRUE(s.Compute(h));
  ASSERT_EQ(s.size(), 60);
  for (int i = 0; i < 60; ++i) EXPECT_NEAR(s.Diagonal(i), inv(i, i), 1e-9 * inv(i, i)) << i;
  // Every pair that shares an entry of H is on the pattern.
  int checked = 0;
  for (int c = 0; c < h.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(h, c); it; ++it) {
      double v = 0;
      ASSERT_TRUE(s.Entry(it.row(), it.col(), &v)) << it.row() << "," << it.col();
      EXPECT_NEAR(v, inv(it.row(), it.col()),
                  1e-9 * std::sqrt(inv(it.row(), it.row()) * inv(it.col(), it.col())));
      ++checked;
    }
  EXPECT_GT(checked, 200);
}

// H by its upper triangle in a given order (the solver's, the global columns last): the same
// inverse.
TEST(SelectedInverse, AGivenOrderGivesTheDenseInverse) {
  const int n = 60, globals = 4;
  const Eigen::SparseMatrix<double> h = ChainWithGlobals(n, globals, 0.5);
  const Eigen::MatrixXd inv = Eigen::MatrixXd(h).inverse();
  Eigen::SparseMatrix<double> upper = h.triangularView<Eigen::Upper>();
  upper.makeCompressed();
  const Eigen::Map<const Eigen::SparseMatrix<double>> map(n, n, static_cast<int>(upper.nonZeros()),
                                                          upper.outerIndexPtr(),
                                                          upper.innerIndexPtr(), upper.valuePtr());
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i < globals ? n - globals + i : i - globals;
  SelectedInverse s;
  ASSERT_TRUE(s.Compute(map, order));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(s.Diagonal(i), inv(i, i), 1e-9 * inv(i, i)) << i;
  for (int g = 0; g < globals; ++g)
    for (int k = 0; k < n; ++k) {
      double v = 0;
      if (h.coeff(g, k) == 0) continue;
      ASSERT_TRUE(s.Entry(g, k, &v)) << g << "," << k;
      EXPECT_NEAR(v, inv(g, k), 1e-9 * std::sqrt(inv(g, g) * inv(k, k)));
    }
  EXPECT_FALSE(s.Compute(map, std::vector<int>(n - 1)));  // not an order of H's columns
}

// The mean of parameters far apart in the chain (pairs outside the pattern), as the smoother's
// bias estimates are the mean of every bias knot.
TEST(SelectedInverse, QuadraticOfAMeanMatchesTheDenseInverse) {
  const Eigen::SparseMatrix<double> h = ChainWithGlobals(60, 4, 0.5);
  const Eigen::MatrixXd inv = Eigen::MatrixXd(h).inverse();
  SelectedInverse s;
  ASSERT_TRUE(s.Compute(h));
  std::vector<std::pair<int, double>> a;
  Eigen::VectorXd dense = Eigen::VectorXd::Zero(60);
  for (int i = 10; i < 60; i += 7) {
    a.emplace_back(i, 1.0 / 8);
    dense[i] = 1.0 / 8;
  }
  const double expected = dense.dot(inv * dense);
  EXPECT_NEAR(s.Quadratic(a), expected, 1e-9 * expected);
  double v = 0;
  EXPECT_FALSE(s.Entry(10, 59, &v));  // the pair is not on the pattern: only Quadratic has it
}

TEST(SelectedInverse, RefusesARankDeficientMatrix) {
  // The last parameter measured by nothing: a zero row and column.
  const Eigen::SparseMatrix<double> h = ChainWithGlobals(30, 3, 0.0);
  Eigen::SparseMatrix<double> z = h;
  for (int c = 0; c < z.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(z, c); it; ++it)
      if (it.row() == 29 || it.col() == 29) it.valueRef() = 0.0;
  SelectedInverse s;
  EXPECT_FALSE(s.Compute(z));
}

}  // namespace
}  // namespace navfuse::smoother
