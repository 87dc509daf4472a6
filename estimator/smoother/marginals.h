// Marginals: the 1-sigma of the global blocks and of every knot's position, heading and speed at
// the solution, from one selected inversion of J^T J (selected_inverse.h).
#pragma once

#include <Eigen/Core>
#include <unordered_map>
#include <utility>
#include <vector>

#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/selected_inverse.h"
#include "estimator/smoother/smoother_internal.h"
#include "estimator/smoother/sparse_cholesky.h"

namespace navfuse {
namespace smoother {

// H^-1 of the solved problem over every block that is estimated (the knots, the bias and wander
// knots, the estimated global blocks), robust weights applied: H the minimizer's normal
// equations at the solution (built.at_solution), or evaluated where the solve left none.
class Marginals {
 public:
  // False when the Jacobian cannot be evaluated or H is rank deficient. H is factored in the
  // solver's fill-reducing order where `solver` analysed H's pattern, else in one of its own;
  // the solver's factor is released first (its memory serves this one).
  bool Compute(const SmootherOptions& o, const Built& built, SparseCholesky* solver = nullptr);
  bool ok() const { return ok_; }
  // The variance of the block's tangent coordinate i; NaN when not computed.
  double Variance(const double* block, int i = 0) const;
  // The ambient covariance of blocks a and b into out (row-major, size(a) x size(b)), zero for
  // a held block; false when not computed.
  bool Block(const double* a, const double* b, double* out) const;
  // The variance of the mean of scalar blocks (their first tangent coordinate), with every
  // pair's covariance; NaN when not computed or a block is held.
  double MeanVariance(const std::vector<const double*>& blocks) const;

 private:
  Eigen::MatrixXd Lift(const double* block, int ambient,
                       int tangent) const;  // d ambient / d tangent

  bool ok_ = false;
  const ceres::Problem* problem_ = nullptr;
  std::unordered_map<const double*, std::pair<int, int>> columns_;  // first column, tangent size
  SelectedInverse inverse_;
};

// result->sigma (and the lateral bias and accel arm sigma) when compute_covariance; a note
// where the problem is rank deficient. Reads result's solved values (WriteSolution first).
void ComputeCovariance(const Prepared& p, const SmootherOptions& o, const Marginals& cov, State* s,
                       SmootherResult* result);

// Every knot's sigma_* when compute_trajectory_sigma.
void ComputeTrajectorySigma(const Prepared& p, const SmootherOptions& o, const Marginals& cov,
                            State* s, SmootherResult* result);

}  // namespace smoother
}  // namespace navfuse
