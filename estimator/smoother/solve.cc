#include "estimator/smoother/solve.h"

#include <algorithm>
#include <string>

namespace navfuse {
namespace smoother {
namespace {

class ProgressForwarder : public ceres::IterationCallback {
 public:
  ProgressForwarder(const SmootherProgressCallback& cb, std::string stage, Clock::time_point t0)
      : cb_(cb), stage_(std::move(stage)), t0_(t0) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (cb_) cb_({stage_, s.iteration, s.cost, Seconds(t0_)});
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const SmootherProgressCallback& cb_;
  std::string stage_;
  Clock::time_point t0_;
};

// Stops the solve when a successful step lowered the cost by less than tolerance (absolute:
// SmootherOptions::solver.cost_tolerance), or by less than relative x the cost.
class CostChangeConvergence : public ceres::IterationCallback {
 public:
  CostChangeConvergence(double tolerance, double relative, double min_radius)
      : tolerance_(tolerance), relative_(relative), min_radius_(min_radius) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    // Not while the trust region is small: a step held back by damping gains little for that
    // reason, not because the optimum is near.
    const double tolerance = std::max(tolerance_, relative_ * s.cost);
    if (s.iteration > 0 && s.step_is_successful && s.cost_change < tolerance &&
        s.trust_region_radius >= min_radius_) {
      converged_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool converged() const { return converged_; }

 private:
  double tolerance_, relative_, min_radius_;
  bool converged_ = false;
};

}  // namespace

ceres::Solver::Options CeresOptions(const SmootherOptions& o) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  // The dense global columns (iron, x_c, offsets) wreck a naive ordering. With no
  // linear_solver_ordering given, Ceres 2.1 lets CHOLMOD choose a fill-reducing (approximate
  // minimum degree) ordering of the normal equations, which puts them last.
  so.max_num_iterations = o.solver.max_iterations;
  so.num_threads = o.solver.num_threads;
  so.function_tolerance = o.solver.function_tolerance;
  so.initial_trust_region_radius = o.solver.initial_trust_region_radius;
  so.gradient_tolerance = o.solver.gradient_tolerance;
  so.parameter_tolerance = o.solver.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.update_state_every_iteration = false;
  return so;
}

namespace {

// The solve by Ceres itself (SmootherSolverOptions::ceres_minimizer).
void CeresSolve(const ceres::Solver::Options& options, ProgressForwarder* fwd,
                CostChangeConvergence* cost_test, ceres::Problem* problem, LmSummary* out) {
  ceres::Solver::Options so = options;
  so.callbacks = {fwd, cost_test};
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  out->initial_cost = summary.initial_cost;
  out->final_cost = summary.final_cost;
  out->iterations = static_cast<int>(summary.iterations.size()) - 1;
  out->termination = ceres::TerminationTypeToString(summary.termination_type);
  out->message = summary.message;
  out->num_parameters = summary.num_effective_parameters;
  out->num_residuals = summary.num_residuals;
}

// The same iteration report for the two minimizers' callbacks.
ceres::IterationSummary AsCeres(const LmIteration& it) {
  ceres::IterationSummary s;
  s.iteration = it.iteration;
  s.cost = it.cost;
  s.cost_change = it.cost_change;
  s.trust_region_radius = it.radius;
  s.step_is_successful = it.step_is_successful;
  return s;
}

}  // namespace

Status Solve(const ceres::Solver::Options& options, const SmootherOptions& o, int pass,
             bool adapting, const SmootherProgressCallback& progress, Clock::time_point t_start,
             SparseCholesky* cholesky, Built* built, SmootherResult* result) {
  ProgressForwarder fwd(progress, pass == 0 ? "solve" : "re-solve", t_start);
  // A solve whose residuals set the noise levels stops early (smoother.h): the solve that
  // follows, on the levels found, is the one that converges.
  CostChangeConvergence cost_test(
      adapting ? std::max(o.solver.cost_tolerance, o.solver.adapt_cost_tolerance)
               : o.solver.cost_tolerance,
      adapting ? o.solver.adapt_relative_tolerance : 0.0, o.solver.cost_test_min_radius);
  LmSummary summary;
  if (o.solver.ceres_minimizer) {
    CeresSolve(options, &fwd, &cost_test, built->problem.get(), &summary);
  } else {
    LmOptions lm;
    lm.max_iterations = options.max_num_iterations;
    lm.function_tolerance = options.function_tolerance;
    lm.gradient_tolerance = options.gradient_tolerance;
    lm.parameter_tolerance = options.parameter_tolerance;
    lm.initial_radius = options.initial_trust_region_radius;
    const auto callback = [&](const LmIteration& it) {
      const ceres::IterationSummary s = AsCeres(it);
      fwd(s);
      return cost_test(s) == ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    };
    // The normal equations at the solution only for the marginals: the previous solve's go
    // first, and a solve without marginals keeps none.
    built->at_solution = LmLinearization{};
    MinimizeLm(lm, callback, built->problem.get(), cholesky, &summary,
               ComputesMarginals(o) ? &built->at_solution : nullptr);
  }
  if (pass == 0) result->initial_cost = summary.initial_cost;
  result->iterations += summary.iterations;
  result->final_cost = summary.final_cost;
  // Stopped by the cost test: USER_SUCCESS; it is our convergence criterion.
  result->converged = summary.termination == "CONVERGENCE" || cost_test.converged();
  result->termination = cost_test.converged() ? std::string("CONVERGENCE") : summary.termination;
  result->num_parameters = summary.num_parameters;
  result->num_residuals = summary.num_residuals;
  if (summary.termination == "FAILURE")
    return Status::Error("smoother: the solve failed: " + summary.message);
  return Status::Ok();
}

}  // namespace smoother
}  // namespace navfuse
