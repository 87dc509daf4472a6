// Find the stops: knots where the car stands, for the zero-velocity and held-heading factors.
// A knot is still when the IMU is quiet over the stationary window and a fix near says slow;
// where no fix is near it must be as quiet as the drive's confirmed stops (their vibration and
// their slow yaw and pitch rotation, learnt from the knots GPS says slow) and, by accel x's
// count from the fixes either side, slowed down.
#pragma once

#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// Sets p->stationary (runs of at least min_stationary_s, ends trimmed) and adds notes to
// p->notes. Needs p->inc (the accel increments bridge fix gaps).
void FindStops(const SmootherOptions& o, Prepared* p);

// How far the pitch gravity is taken out of accel x with (ImuPoint::g_sin_pitch: the gyro's
// where model.gyro_pitch_tau_s uses it, else the IMU's own) moves while the car stands
// (p->stationary), RMS over the stops of at least min_stop_s, rad; NaN without such stops. The
// true pitch is constant there, so this is the AHRS settling from the braking before, as far as
// it reaches that pitch: the level a stop pins the accel bias to is that uncertain. *stops (if
// given): how many stops the RMS is over.
double PitchDriftAtStops(const Prepared& p, double min_stop_s, int* stops = nullptr);

}  // namespace smoother
}  // namespace navfuse
