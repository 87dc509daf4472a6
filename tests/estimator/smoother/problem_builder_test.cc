// BuildProblem: the problem Ceres checks as it is built (SmootherSolverOptions::check_problem) is
// the one built without the checks, block for block: the builder never aliases a block or gives
// one twice to a factor, which the checks would stop with a fatal error.
#include "estimator/smoother/problem_builder.h"

#include <gtest/gtest.h>

#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {
namespace {

void ExpectSameSolution(const SmootherResult& a, const SmootherResult& b) {
  EXPECT_EQ(a.num_residuals, b.num_residuals);
  EXPECT_EQ(a.num_parameters, b.num_parameters);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.final_cost, b.final_cost);
  ASSERT_EQ(a.knots.size(), b.knots.size());
  for (size_t k = 0; k < a.knots.size(); ++k) {
    EXPECT_EQ(a.knots[k].east_m, b.knots[k].east_m) << k;
    EXPECT_EQ(a.knots[k].heading_rad, b.knots[k].heading_rad) << k;
  }
}

// A short drive solved with and without Ceres' checks, under model options that give each
// global block its own factors (accel x's own arm, the vertical iron with its coupling).
TEST(ProblemBuilder, CeresChecksPassAndChangeNothing) {
  SimulatorOptions so;
  so.seed = 11;
  so.duration_s = 240;
  const Drive drive = Simulate(so).drive;
  for (const bool own_arm : {false, true}) {
    SmootherOptions o;
    o.marginals.compute_trajectory_sigma = false;
    o.model.accel_x_arm_is_x_c = !own_arm;
    o.model.estimate_vertical_coupling = own_arm;
    SmootherResult plain, checked;
    ASSERT_TRUE(SmoothDrive(drive, o, nullptr, nullptr, &plain).ok());
    o.solver.check_problem = true;
    ASSERT_TRUE(SmoothDrive(drive, o, nullptr, nullptr, &checked).ok());
    EXPECT_GT(checked.num_residuals, 1000);
    ExpectSameSolution(plain, checked);
  }
}

// The outage re-solve with blocks held at the full solve's values, checked the same way.
TEST(ProblemBuilder, CeresChecksPassWithHeldBlocks) {
  SimulatorOptions so;
  so.seed = 12;
  so.duration_s = 300;
  const Drive drive = Simulate(so).drive;
  SmootherOptions o;
  o.marginals.compute_covariance = false;
  o.marginals.compute_trajectory_sigma = false;
  o.hold.keep_values = true;
  SmootherResult full;
  ASSERT_TRUE(SmoothDrive(drive, o, nullptr, nullptr, &full).ok());
  o.hold.values = full.state;
  o.hold.globals = o.hold.biases = true;
  OutageResult plain, checked;
  ASSERT_TRUE(SmoothDriveOutages(drive, o, nullptr, OutageOptions(), {}, nullptr, &plain).ok());
  o.solver.check_problem = true;
  ASSERT_TRUE(SmoothDriveOutages(drive, o, nullptr, OutageOptions(), {}, nullptr, &checked).ok());
  ASSERT_FALSE(checked.windows.empty());
  ExpectSameSolution(plain.solution, checked.solution);
}

}  // namespace
}  // namespace navfuse
