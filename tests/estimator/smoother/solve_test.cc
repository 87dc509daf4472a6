// Solve: the normal equations at the solution are kept for the marginals, and only for them;
// the first solve's stop is relative to its cost.
#include "estimator/smoother/solve.h"

#include <gtest/gtest.h>

#include <memory>

namespace navfuse {
namespace smoother {
namespace {

struct Quadratic {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = x[0] - T(3.0);
    r[1] = T(2.0) * (x[1] + x[0]);
    return true;
  }
};

// x solved from x0 under o; built keeps what Solve left.
Status SolveQuadratic(const SmootherOptions& o, double* x, Built* built) {
  built->problem = std::make_unique<ceres::Problem>();
  built->problem->AddResidualBlock(new ceres::AutoDiffCostFunction<Quadratic, 2, 2>(new Quadratic),
                                   nullptr, x);
  SparseCholesky cholesky;
  SmootherResult result;
  return Solve(CeresOptions(o), o, 0, false, {}, Clock::now(), &cholesky, built, &result);
}

TEST(Solve, NormalEquationsAtTheSolutionOnlyForTheMarginals) {
  SmootherOptions o;
  o.marginals.compute_covariance = false;
  o.marginals.compute_trajectory_sigma = false;
  double x[2] = {0.0, 1.0};
  Built none;
  ASSERT_TRUE(SolveQuadratic(o, x, &none).ok());
  EXPECT_NEAR(x[0], 3.0, 1e-8);
  EXPECT_FALSE(none.at_solution.equations);
  EXPECT_TRUE(none.at_solution.jtj.empty());
  for (const bool covariance : {false, true}) {
    o.marginals.compute_covariance = covariance;
    o.marginals.compute_trajectory_sigma = !covariance;
    double y[2] = {0.0, 1.0};
    Built kept;
    ASSERT_TRUE(SolveQuadratic(o, y, &kept).ok());
    ASSERT_TRUE(kept.at_solution.equations);
    EXPECT_EQ(kept.at_solution.equations->num_columns(), 2);
    EXPECT_EQ(kept.at_solution.jtj.size(), 3u);  // the upper triangle of a dense 2 x 2
    EXPECT_EQ(y[0], x[0]);
  }
}

// A cube root found from far off, beside a residual no step can lower: a large cost whose last
// steps lower it by little relative to itself.
struct CubeRootBesideAFloor {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = T(100.0) * (x[0] * x[0] * x[0] - T(8.0));
    r[1] = T(1000.0);
    return true;
  }
};

// The iterations of a solve from x = 10 (adapting: the first solve's stop).
int IterationsToTheCubeRoot(const SmootherOptions& o, bool adapting) {
  double x = 10.0;
  Built built;
  built.problem = std::make_unique<ceres::Problem>();
  built.problem->AddResidualBlock(
      new ceres::AutoDiffCostFunction<CubeRootBesideAFloor, 2, 1>(new CubeRootBesideAFloor),
      nullptr, &x);
  SparseCholesky cholesky;
  SmootherResult result;
  EXPECT_TRUE(
      Solve(CeresOptions(o), o, 0, adapting, {}, Clock::now(), &cholesky, &built, &result).ok());
  EXPECT_NEAR(x, 2.0, adapting ? 1e-2 : 1e-6);
  return result.iterations;
}

TEST(Solve, TheFirstSolveStopsRelativeToItsCost) {
  SmootherOptions o;
  o.marginals.compute_covariance = false;
  o.marginals.compute_trajectory_sigma = false;
  o.solver.cost_test_min_radius = 0.0;
  o.solver.adapt_relative_tolerance = 0.0;
  const int absolute = IterationsToTheCubeRoot(o, true);
  o.solver.adapt_relative_tolerance = 1e-3;  // of a cost of 5e5: 500
  const int relative = IterationsToTheCubeRoot(o, true);
  EXPECT_LT(relative, absolute);
  // The solve that converges keeps the absolute cost_tolerance.
  EXPECT_EQ(IterationsToTheCubeRoot(o, false), [&] {
    SmootherOptions without = o;
    without.solver.adapt_relative_tolerance = 0.0;
    return IterationsToTheCubeRoot(without, false);
  }());
}

}  // namespace
}  // namespace smoother
}  // namespace navfuse
