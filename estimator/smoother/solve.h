// Solve: Levenberg-Marquardt on the built problem, converged by Ceres' tests or by a small
// absolute cost change (SmootherOptions::solver.cost_tolerance), the solver's report into the
// result.
#pragma once

#include <ceres/ceres.h>

#include "drivers/status.h"
#include "estimator/smoother/lm_solver.h"
#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// The Ceres options every solve of the drive uses.
ceres::Solver::Options CeresOptions(const SmootherOptions& o);

// One solve of built from its blocks' current values, by navfuse's Levenberg-Marquardt
// (lm_solver.h, the factorisation's analysis kept in cholesky) or by Ceres' (pass 0: "solve", later
// "re-solve"). adapting: the residuals are to set the noise levels, so the solve stops at the
// looser adapt_cost_tolerance. Adds the iterations to result and sets its cost and termination.
Status Solve(const ceres::Solver::Options& options, const SmootherOptions& o, int pass,
             bool adapting, const SmootherProgressCallback& progress, Clock::time_point t_start,
             SparseCholesky* cholesky, Built* built, SmootherResult* result);

}  // namespace smoother
}  // namespace navfuse
