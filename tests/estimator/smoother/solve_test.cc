// Solve: the normal equations at the solution are kept for the marginals, and only for them.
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

}  // namespace
}  // namespace smoother
}  // namespace navfuse
