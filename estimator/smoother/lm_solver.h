// Levenberg-Marquardt over a ceres::Problem's residual blocks, as Ceres' trust-region
// minimizer runs it (its step control, robust correction and convergence tests), with the
// normal equations assembled straight into a fixed pattern (normal_equations.h) and factored by
// a SparseCholesky that keeps its symbolic analysis between iterations and between the solves
// of a drive: Ceres rebuilds its program, the J^T J product's structure and the analysis on
// every Solve.
#pragma once

#include <ceres/ceres.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "estimator/smoother/normal_equations.h"
#include "estimator/smoother/sparse_cholesky.h"

namespace navfuse {
namespace smoother {

struct LmOptions {
  int max_iterations = 50;
  double function_tolerance = 1e-6;   // |cost change| / cost, as Ceres'
  double gradient_tolerance = 1e-10;  // max norm of the gradient
  double parameter_tolerance = 1e-8;  // step norm / (state norm + this)
  double initial_radius = 1e4;        // 1/damping of the first step
};

struct LmIteration {
  int iteration = 0;
  double cost = 0;         // after the step (the step's cost where it was taken)
  double cost_change = 0;  // cost before - cost of the candidate
  double radius = 0;       // trust region after the step's update
  bool step_is_successful = false;
};

struct LmSummary {
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  // Ceres' names: CONVERGENCE, NO_CONVERGENCE, USER_SUCCESS (the callback stopped it), FAILURE.
  std::string termination;
  std::string message;
  int num_parameters = 0, num_residuals = 0;
};

// Called after every iteration (iteration 0: the start); true stops the solve (USER_SUCCESS).
using LmCallback = std::function<bool(const LmIteration&)>;

// The normal equations at the solution (J^T J's upper triangle in equations' pattern): the
// marginals' matrix, without evaluating the problem again.
struct LmLinearization {
  std::unique_ptr<const NormalEquations> equations;
  std::vector<double> jtj;
};

// Minimises problem from its blocks' current values, leaving them at the solution; at_solution
// (if given) receives the normal equations there.
void MinimizeLm(const LmOptions& options, const LmCallback& callback, ceres::Problem* problem,
                SparseCholesky* cholesky, LmSummary* summary,
                LmLinearization* at_solution = nullptr);

}  // namespace smoother
}  // namespace navfuse
