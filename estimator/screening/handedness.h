// The GPS track's handedness against the gyro, checked once while a job prepares its drive: a
// recording whose longitudes lost their sign (a bare .mat matrix has no hemisphere letters) is
// the mirror image of the drive, its track turning left where the gyro turns right. The readers
// leave such a drive as it is (with a "longitude sign unverified" note where the layout could
// not say); the job mends it before anything uses the fixes.
#pragma once

#include <cstddef>

#include "drivers/drive.h"
#include "drivers/samples.h"

namespace navfuse {

// The correlation of the GPS course rate (from successive fixes moving > 3 m/s, at most 3 s
// apart) with the mean gyro z over the same interval (its sign from which way gravity reads).
struct GpsHandedness {
  double correlation = kNaN;
  size_t pairs = 0;       // course-rate samples compared
  bool decided = false;   // at least 20 pairs and |correlation| >= 0.5
  bool mirrored = false;  // correlation <= -0.5: the track is the mirror image of the drive
};
GpsHandedness CheckGpsHandedness(const Drive& drive);

// CheckGpsHandedness(*drive); where it says mirrored, every fix's longitude negated. Returns the
// check.
GpsHandedness MendGpsHandedness(Drive* drive);

}  // namespace navfuse
