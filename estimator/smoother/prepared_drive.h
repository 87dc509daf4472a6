// Prepare the drive: the usable IMU samples (levelled, the Euler yaw rate, gravity along a_x
// and a_y), the usable fixes in the local frame, the knot and bias-knot grids and the
// magnetometer's mean per knot. Everything later steps read from the drive, read once.
#pragma once

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// Fills p except p->inc (IntegrateKnotIncrements) and p->stationary (FindStops). Errors: too
// few IMU samples, too short, no GPS fix. The drive arrives mended: a mirrored GPS track is
// the job's to put right (estimator/screening/handedness.h), before anything uses the fixes.
Status PrepareDrive(const Drive& drive, const SmootherOptions& o, Prepared* p);

}  // namespace smoother
}  // namespace navfuse
