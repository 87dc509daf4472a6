// Marginals: the 1-sigma of the global blocks (ceres::Covariance) and of every knot's
// position, heading and speed (selected inversion of J^T J), at the solution.
#pragma once

#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// result->sigma (and the lateral bias and accel arm sigma) when compute_covariance; a note
// where the problem is rank deficient. Reads result's solved values (WriteSolution first).
void ComputeCovariance(const Prepared& p, const SmootherOptions& o, const Built& built,
                       const SmootherProgressCallback& progress, Clock::time_point t_start,
                       State* s, SmootherResult* result);

// Every knot's sigma_* when compute_trajectory_sigma (and the vertical iron is estimated: a
// held hard-iron z is a constant column).
void ComputeTrajectorySigma(const Prepared& p, const SmootherOptions& o, const Built& built,
                            State* s, SmootherResult* result);

}  // namespace smoother
}  // namespace navfuse
