// The solution into SmootherResult: the knots, the calibration in the project's gauge
// (horizontal soft iron of determinant 1, B_h in gauss), the field residual along the road,
// and the solve's counts.
#pragma once

#include <Eigen/Core>
#include <array>

#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// The soft iron matrix of (soft_h, soft_v), scaled to a horizontal block of determinant 1.
Eigen::Matrix3d NormalisedSoftIron(const std::array<double, 3>& h, const std::array<double, 3>& v);

// The levels used (eff: after adaptation), the GPS counts and their notes.
void SummariseSolve(const Prepared& p, const SmootherOptions& o, const SmootherOptions& eff,
                    const Built& built, SmootherResult* result);

// Knots, calibration and field residual from s; the sigma set to NaN (ComputeCovariance fills
// them).
void WriteSolution(const Prepared& p, const SmootherOptions& o, const State& s,
                   SmootherResult* result);

}  // namespace smoother
}  // namespace navfuse
