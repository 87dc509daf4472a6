// Build the problem: one Ceres problem over the whole drive, a builder function per factor
// family (AddIntervalFactors, AddKnotFactors, AddGpsFactors, AddBiasWalks, AddPriors), called
// in a fixed order (the order of the residual blocks is Ceres' order: it is part of the
// result's last bits).
#pragma once

#include <ceres/ceres.h>

#include <memory>
#include <vector>

#include "estimator/smoother/lm_solver.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

struct Built {
  // The problem's factors and losses (it does not own them), declared before it: destroyed
  // after it.
  std::vector<std::unique_ptr<ceres::CostFunction>> cost_functions;
  std::vector<std::unique_ptr<ceres::LossFunction>> loss_functions;
  std::unique_ptr<ceres::Problem> problem;
  size_t gps_used = 0, gps_velocity_used = 0;
  std::vector<ceres::ResidualBlockId> lateral;  // moving intervals only
  std::vector<int> lateral_index;               // their interval k
  std::vector<ceres::ResidualBlockId> accel;
  std::vector<int> accel_index;
  // After the last solve by navfuse's minimizer (solve.h), where the marginals are computed
  // (ComputesMarginals); else empty.
  LmLinearization at_solution;
};

// The problem over state s (its blocks are s's members). The GPS brackets are chosen with
// tau_bracket, the time offset they assume.
Built BuildProblem(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                   double tau_bracket, State* s);

// The global parameter blocks (magnetometer calibration, offsets, arms), in one list, written
// once: the marginals take theirs from it. estimated is false where the options hold a block
// constant or tie it to another (accel_x_arm_is_x_c).
struct GlobalBlock {
  const char* name;
  double* values;
  int size;
  bool estimated;
};
std::vector<GlobalBlock> GlobalBlocks(State* s, const SmootherOptions& o);

}  // namespace smoother
}  // namespace navfuse
