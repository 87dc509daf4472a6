#include "estimator/smoother/held_blocks.h"

#include <glog/logging.h>

#include <algorithm>
#include <string>
#include <vector>

#include "estimator/smoother/problem_builder.h"

namespace navfuse {
namespace smoother {
namespace {

void Hold(const double* value, int size, double* block, ceres::Problem* problem) {
  // A block no factor uses (accel x's arm tied to x_c) is not in the problem.
  if (!problem->HasParameterBlock(block)) return;
  std::copy(value, value + size, block);
  problem->SetParameterBlockConstant(block);
}

}  // namespace

void HoldBlocks(const Prepared& p, const SmootherOptions& o, State* s, ceres::Problem* problem) {
  const SmootherHold& h = o.hold;
  if (!h.values) return;
  State v = *h.values;  // GlobalBlocks takes a mutable state
  const std::vector<GlobalBlock> from = GlobalBlocks(&v, o);
  const std::vector<GlobalBlock> to = GlobalBlocks(s, o);
  const std::vector<std::string>& names = h.global_names;
  for (size_t i = 0; i < to.size(); ++i) {
    if (h.globals || std::find(names.begin(), names.end(), to[i].name) != names.end())
      Hold(from[i].values, to[i].size, to[i].values, problem);
  }
  if (!h.biases) return;
  CHECK_EQ(v.gyro_bias.size(), s->gyro_bias.size()) << "held values from another drive";
  CHECK_EQ(v.wander.size(), s->wander.size()) << "held values from another drive";
  for (size_t j = 0; j < s->gyro_bias.size(); ++j) {
    Hold(&v.gyro_bias[j], 1, &s->gyro_bias[j], problem);
    Hold(&v.accel_bias[j], 1, &s->accel_bias[j], problem);
  }
  // Wander knot i sits at fix time i tw (AddGpsFactors); inside a window it is left to the walk.
  const double tw = o.knots.gps_wander_knot_interval_s;
  for (size_t i = 0; i < s->wander.size(); ++i)
    if (!InAny(p.t0_unix + i * tw, o.gps_excluded_s))
      Hold(v.wander[i].data(), 2, s->wander[i].data(), problem);
}

void HoldStops(const SmootherOptions& o, Prepared* p) {
  const std::vector<char>& held = o.hold.stationary;
  if (held.empty()) return;
  CHECK_EQ(held.size(), p->stationary.size()) << "held stops from another drive";
  p->stationary = held;
}

}  // namespace smoother
}  // namespace navfuse
