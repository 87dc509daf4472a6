// Find the stops: knots where the car stands, for the zero-velocity and held-heading factors.
// A knot is still when the IMU is quiet over the stationary window and a fix near says slow;
// where no fix is near it must be as quiet as the drive's confirmed stops and, by accel x's
// count from the fixes either side, slowed down.
#pragma once

#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// Sets p->stationary (runs of at least min_stationary_s, ends trimmed) and adds notes to
// p->notes. Needs p->inc (the accel increments bridge fix gaps).
void FindStops(const SmootherOptions& o, Prepared* p);

}  // namespace smoother
}  // namespace navfuse
