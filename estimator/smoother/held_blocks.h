// Hold blocks (and the stops) at another solve's values (SmootherHold): the outage evaluation's
// all-else-known bound, where only the trajectory is left to the data.
#pragma once

#include <ceres/ceres.h>

#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// The blocks o.hold names set to o.hold.values' and held constant in problem (built at s): the
// global blocks (GlobalBlocks) with hold.globals; the gyro and accel bias knots and the GPS
// wander knots outside o.gps_excluded_s with hold.biases. Nothing without hold.values. The
// values must come from the same drive (the same knot grids).
void HoldBlocks(const Prepared& p, const SmootherOptions& o, State* s, ceres::Problem* problem);

// The stops o.hold.stationary gives in place of p's (nothing without it). Same drive, same knots.
void HoldStops(const SmootherOptions& o, Prepared* p);

}  // namespace smoother
}  // namespace navfuse
