// The smoother's own Levenberg-Marquardt (lm_solver.h) against Ceres: its normal equations
// against Ceres' Jacobian, its minimum against ceres::Solve's, its sparse Cholesky against a
// dense one, and the smoother's solution by each on a simulated drive.
#include "estimator/smoother/lm_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/normal_equations.h"
#include "estimator/smoother/sparse_cholesky.h"

namespace navfuse {
namespace smoother {
namespace {

// y = exp(a x + b) + c * sin(x) sampled with outliers: a, b in one block under a manifold that
// holds neither (an identity-sized SubsetManifold would be empty, so a 3-vector with its third
// coordinate held), c alone, a constant offset block.
struct CurveResidual {
  double x, y;
  template <typename T>
  bool operator()(const T* ab, const T* c, const T* offset, T* r) const {
    r[0] = T(y) - exp(ab[0] * T(x) + ab[1]) - c[0] * sin(T(x)) - offset[0] - ab[2];
    r[1] = T(0.1) * (ab[0] - T(0.3)) * T(x);
    return true;
  }
};

struct Curve {
  std::vector<double> ab = {0.1, 0.0, 0.05}, c = {0.5}, offset = {0.2};
  ceres::Problem problem;
  explicit Curve(bool robust) {
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 0.05);
    for (int i = 0; i < 60; ++i) {
      const double x = 0.05 * i;
      double y = std::exp(0.3 * x + 0.1) + 0.7 * std::sin(x) + 0.2 + 0.05 + noise(rng);
      if (i % 17 == 5) y += 3;  // outliers
      auto* cost =
          new ceres::AutoDiffCostFunction<CurveResidual, 2, 3, 1, 1>(new CurveResidual{x, y});
      problem.AddResidualBlock(cost, robust ? new ceres::CauchyLoss(0.2) : nullptr, ab.data(),
                               c.data(), offset.data());
    }
    problem.SetManifold(ab.data(), new ceres::SubsetManifold(3, {2}));
    problem.SetParameterBlockConstant(offset.data());
  }
};

TEST(LmSolver, NormalEquationsAreCeresJacobiansProducts) {
  Curve curve(true);
  const NormalEquations ne(curve.problem);
  ASSERT_EQ(ne.num_columns(), 3);  // a, b (the manifold's tangent) and c
  double cost = 0;
  std::vector<double> g, h;
  ASSERT_TRUE(ne.Linearize(&cost, &g, &h));
  ceres::Problem::EvaluateOptions eo;
  // The columns in the order the residual blocks reach the blocks.
  eo.parameter_blocks = {curve.ab.data(), curve.c.data()};
  double ceres_cost = 0;
  std::vector<double> ceres_g;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(curve.problem.Evaluate(eo, &ceres_cost, nullptr, &ceres_g, &crs));
  EXPECT_NEAR(cost, ceres_cost, 1e-12 * ceres_cost);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) j(r, crs.cols[k]) = crs.values[k];
  const Eigen::MatrixXd jtj = j.transpose() * j;

  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(g[c], ceres_g[c], 1e-10 * (1 + std::abs(ceres_g[c])));
    for (int k = ne.column_start()[c]; k < ne.column_start()[c + 1]; ++k)
      EXPECT_NEAR(h[k], jtj(ne.row_index()[k], c),
                  1e-10 * (1 + std::abs(jtj(ne.row_index()[k], c))))
          << ne.row_index()[k] << "," << c;
  }
  // The upper triangle, the diagonal last in each column.
  for (int c = 0; c < 3; ++c) EXPECT_EQ(ne.row_index()[ne.column_start()[c + 1] - 1], c);
}

TEST(LmSolver, ReachesCeresMinimum) {
  for (const bool robust : {false, true}) {
    Curve ours(robust), theirs(robust);
    LmOptions lo;
    lo.function_tolerance = 1e-14;
    lo.gradient_tolerance = 1e-14;
    lo.parameter_tolerance = 1e-14;
    SparseCholesky cholesky;
    LmSummary summary;
    MinimizeLm(lo, nullptr, &ours.problem, &cholesky, &summary);
    EXPECT_EQ(summary.termination, "CONVERGENCE") << summary.message;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-14;
    ceres::Solver::Summary cs;
    ceres::Solve(so, &theirs.problem, &cs);
    EXPECT_NEAR(summary.final_cost, cs.final_cost, 1e-9 * cs.final_cost);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours.ab[i], theirs.ab[i], 1e-7) << i;
    EXPECT_NEAR(ours.c[0], theirs.c[0], 1e-7);
    EXPECT_EQ(ours.ab[2], 0.05);     // held by the manifold
    EXPECT_EQ(ours.offset[0], 0.2);  // constant
    EXPECT_LT(summary.final_cost, summary.initial_cost);
  }
}

TEST(LmSolver, CallbackStopsTheSolveAtItsIteration) {
  Curve curve(false);
  SparseCholesky cholesky;
  LmSummary summary;
  int calls = 0;
  MinimizeLm(
      LmOptions(), [&](const LmIteration& it) { return ++calls, it.iteration == 2; },
      &curve.problem, &cholesky, &summary);
  EXPECT_EQ(summary.termination, "USER_SUCCESS");
  EXPECT_EQ(summary.iterations, 2);
  EXPECT_EQ(calls, 3);  // iterations 0, 1 and 2
}

// A random symmetric positive definite matrix: a chain (banded) part and a dense border of
// `border` columns coupled to every other, as the smoother's knots and global parameters.
Eigen::MatrixXd ArrowMatrix(int n, int border, int seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2 * n, n);
  for (int r = 0; r < 2 * n; ++r) {
    const int c = r / 2;
    j(r, c) = 1 + u(rng);
    if (c + 1 < n - border) j(r, c + 1) = u(rng);
    for (int b = n - border; b < n; ++b) j(r, b) = u(rng);
  }
  return j.transpose() * j + 0.1 * Eigen::MatrixXd::Identity(n, n);
}

void UpperPattern(const Eigen::MatrixXd& a, std::vector<int>* cs, std::vector<int>* ri,
                  std::vector<double>* v) {
  cs->assign(1, 0);
  ri->clear();
  v->clear();
  for (int c = 0; c < a.cols(); ++c) {
    for (int r = 0; r <= c; ++r) {
      if (a(r, c) == 0) continue;
      ri->push_back(r);
      v->push_back(a(r, c));
    }
    cs->push_back(static_cast<int>(ri->size()));
  }
}

TEST(LmSolver, SparseCholeskySolvesWithAndWithoutADenseBorder) {
  // n = 400: more than 64 columns reached makes a border column; n = 40: no border.
  for (const auto& [n, border] : std::vector<std::pair<int, int>>{{400, 5}, {40, 3}}) {
    SparseCholesky chol;
    for (int seed = 1; seed <= 2; ++seed) {
      const Eigen::MatrixXd a = ArrowMatrix(n, border, seed);
      std::vector<int> cs, ri;
      std::vector<double> v;
      UpperPattern(a, &cs, &ri, &v);
      ASSERT_TRUE(chol.Factor(cs, ri, v));
      std::vector<double> b(n), x;
      for (int i = 0; i < n; ++i) b[i] = std::sin(i + seed);
      ASSERT_TRUE(chol.Solve(b, &x));
      const Eigen::VectorXd expect = a.ldlt().solve(Eigen::Map<Eigen::VectorXd>(b.data(), n));
      for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], expect[i], 1e-9 * (1 + std::abs(expect[i])));
    }
    EXPECT_EQ(chol.analyses(), 1) << n;  // the second matrix had the same pattern
  }
  // Not positive definite: refused.
  Eigen::MatrixXd a = ArrowMatrix(40, 0, 3);
  a(7, 7) = -1;
  std::vector<int> cs, ri;
  std::vector<double> v;
  UpperPattern(a, &cs, &ri, &v);
  SparseCholesky chol;
  EXPECT_FALSE(chol.Factor(cs, ri, v));
}

// The factor's order, which the marginals reuse: every column once, the border last, and only
// for the pattern analysed.
TEST(LmSolver, SparseCholeskyOrderHasEveryColumnOnceAndTheBorderLast) {
  const int n = 400, border = 5;
  std::vector<int> cs, ri;
  std::vector<double> v;
  UpperPattern(ArrowMatrix(n, border, 1), &cs, &ri, &v);
  SparseCholesky chol;
  EXPECT_TRUE(chol.Order(cs, ri).empty());  // nothing analysed yet
  ASSERT_TRUE(chol.Factor(cs, ri, v));
  const std::vector<int> order = chol.Order(cs, ri);
  ASSERT_EQ(order.size(), static_cast<size_t>(n));
  std::vector<int> seen(n, 0);
  for (int q : order) {
    ASSERT_GE(q, 0);
    ASSERT_LT(q, n);
    ++seen[q];
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), n);
  for (int c = n - border; c < n; ++c) EXPECT_GE(order[c], n - border) << c;
  std::vector<int> cs2, ri2;
  UpperPattern(ArrowMatrix(40, 3, 1), &cs2, &ri2, &v);
  EXPECT_TRUE(chol.Order(cs2, ri2).empty());
}

TEST(LmSolver, SmootherSolutionIsCeresOwn) {
  SimulatorOptions so;
  so.seed = 2;
  so.duration_s = 400;
  const SimulatedDrive sim = Simulate(so);
  SmootherOptions o;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult ours, ceres_own;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &ours).ok());
  o.solver.ceres_minimizer = true;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &ceres_own).ok());
  EXPECT_TRUE(ours.converged);
  EXPECT_EQ(ours.iterations, ceres_own.iterations);
  EXPECT_NEAR(ours.final_cost, ceres_own.final_cost, 1e-8 * ceres_own.final_cost);
  const Calibration &a = ours.calibration, &b = ceres_own.calibration;
  EXPECT_NEAR(a.heading_offset_deg, b.heading_offset_deg, 1e-6);
  EXPECT_NEAR(a.x_c_m, b.x_c_m, 1e-6);
  EXPECT_NEAR(a.velocity_scale, b.velocity_scale, 1e-8);
  EXPECT_NEAR(a.gps_time_offset_s, b.gps_time_offset_s, 1e-7);
  EXPECT_NEAR((a.hard_iron_gauss - b.hard_iron_gauss).norm(), 0, 1e-8);
  EXPECT_NEAR((a.soft_iron - b.soft_iron).norm(), 0, 1e-7);
  ASSERT_EQ(ours.knots.size(), ceres_own.knots.size());
  double worst = 0;
  for (size_t k = 0; k < ours.knots.size(); ++k)
    worst = std::max(worst, std::hypot(ours.knots[k].east_m - ceres_own.knots[k].east_m,
                                       ours.knots[k].north_m - ceres_own.knots[k].north_m));
  EXPECT_LT(worst, 1e-5);
}

}  // namespace
}  // namespace smoother
}  // namespace navfuse
