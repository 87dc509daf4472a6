#include "estimator/smoother/lm_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace navfuse {
namespace smoother {
namespace {

// Ceres' trust-region constants (Solver::Options defaults).
constexpr double kMinRelativeDecrease = 1e-3;
constexpr double kMaxRadius = 1e16;
constexpr double kMinRadius = 1e-32;
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;

double Norm(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double MaxNorm(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s = std::max(s, std::abs(x));
  return s;
}

// delta' H delta with H given by its upper triangle.
double Quadratic(const NormalEquations& ne, const std::vector<double>& h,
                 const std::vector<double>& delta) {
  const std::vector<int>& cs = ne.column_start();
  const std::vector<int>& ri = ne.row_index();
  double s = 0;
  for (int c = 0; c < ne.num_columns(); ++c) {
    for (int k = cs[c]; k < cs[c + 1]; ++k) {
      const double v = h[k] * delta[ri[k]] * delta[c];
      s += ri[k] == c ? v : 2 * v;
    }
  }
  return s;
}

// The Levenberg-Marquardt step: (H + diag(H)/radius) delta = -g, diag(H) clamped as Ceres
// clamps it. False where the damped matrix does not factor.
bool Step(const NormalEquations& ne, const std::vector<double>& h, const std::vector<double>& g,
          double radius, SparseCholesky* cholesky, std::vector<double>* damped_h,
          std::vector<double>* delta) {
  std::vector<double>& damped = *damped_h;
  damped.assign(h.begin(), h.end());
  const std::vector<int>& cs = ne.column_start();
  for (int c = 0; c < ne.num_columns(); ++c) {
    const int d = cs[c + 1] - 1;  // the diagonal, last in its column
    damped[d] += std::min(kMaxDiagonal, std::max(kMinDiagonal, h[d])) / radius;
  }
  if (!cholesky->Factor(cs, ne.row_index(), damped)) return false;
  std::vector<double> minus_g(g.size());
  for (size_t i = 0; i < g.size(); ++i) minus_g[i] = -g[i];
  if (!cholesky->Solve(minus_g, delta)) return false;
  for (double x : *delta)
    if (!std::isfinite(x)) return false;
  return true;
}

struct LmState {
  double cost = 0, radius = 0, decrease = 2;
  std::vector<double> x, g, h;
  std::vector<double> damped;  // the step's matrix, its memory kept between steps
};

}  // namespace

void MinimizeLm(const LmOptions& options, const LmCallback& callback, ceres::Problem* problem,
                SparseCholesky* cholesky, LmSummary* summary, LmLinearization* at_solution) {
  *summary = LmSummary{};
  auto equations = std::make_unique<const NormalEquations>(*problem);
  const NormalEquations& ne = *equations;
  summary->num_parameters = ne.num_columns();
  summary->num_residuals = ne.num_residuals();
  LmState s;
  s.x = ne.Values();
  s.radius = options.initial_radius;
  if (!ne.Linearize(&s.cost, &s.g, &s.h)) {
    summary->termination = "FAILURE";
    summary->message = "the initial values could not be evaluated";
    return;
  }
  summary->initial_cost = summary->final_cost = s.cost;
  const auto finish = [&](const char* termination, const char* message) {
    ne.SetValues(s.x);
    summary->final_cost = s.cost;
    summary->termination = termination;
    summary->message = message;
    if (at_solution) {
      at_solution->jtj = std::move(s.h);
      at_solution->equations = std::move(equations);
    }
  };
  if (callback && callback({0, s.cost, 0, s.radius, false}))
    return finish("USER_SUCCESS", "stopped by the callback");
  if (MaxNorm(s.g) <= options.gradient_tolerance)
    return finish("CONVERGENCE", "gradient tolerance reached");
  std::vector<double> delta;
  for (int it = 1; it <= options.max_iterations; ++it) {
    summary->iterations = it;
    LmIteration report{it, s.cost, 0, s.radius, false};
    bool valid = Step(ne, s.h, s.g, s.radius, cholesky, &s.damped, &delta);
    double model_change = 0;
    if (valid) {
      double gd = 0;
      for (size_t i = 0; i < delta.size(); ++i) gd += s.g[i] * delta[i];
      model_change = -(gd + 0.5 * Quadratic(ne, s.h, delta));
      valid = model_change > 0;
    }
    if (valid) {
      if (Norm(delta) <= options.parameter_tolerance * (Norm(s.x) + options.parameter_tolerance))
        return finish("CONVERGENCE", "parameter tolerance reached");
      ne.SetValuesPlus(s.x, delta);
      double candidate = std::numeric_limits<double>::max();
      if (!ne.Cost(&candidate)) candidate = std::numeric_limits<double>::max();
      report.cost_change = s.cost - candidate;
      if (std::abs(report.cost_change) <= options.function_tolerance * s.cost)
        return finish("CONVERGENCE", "function tolerance reached");
      const double rho = report.cost_change / model_change;
      if (rho > kMinRelativeDecrease) {
        report.step_is_successful = true;
        s.x = ne.Values();
        s.radius =
            std::min(kMaxRadius, s.radius / std::max(1.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3)));
        s.decrease = 2;
        if (!ne.Linearize(&s.cost, &s.g, &s.h)) {
          s.cost = candidate;
          finish("FAILURE", "the Jacobian could not be evaluated at an accepted step");
          if (at_solution) *at_solution = LmLinearization{};
          return;
        }
        report.cost = s.cost;
      }
    }
    if (!report.step_is_successful) {
      s.radius /= s.decrease;
      s.decrease *= 2;
    }
    report.radius = s.radius;
    if (callback && callback(report)) return finish("USER_SUCCESS", "stopped by the callback");
    if (report.step_is_successful && MaxNorm(s.g) <= options.gradient_tolerance)
      return finish("CONVERGENCE", "gradient tolerance reached");
    if (s.radius < kMinRadius) return finish("CONVERGENCE", "minimum trust region radius reached");
  }
  finish("NO_CONVERGENCE", "maximum number of iterations reached");
}

}  // namespace smoother
}  // namespace navfuse
