// The GPS track's handedness against the gyro, settled once while a job prepares its drive: a
// recording whose longitudes lost their sign is the mirror image of the drive (the track turns
// left where the gyro turns right). The check is drivers' GpsHandedness (drivers/readers.h), the
// one the readers also run on layouts that cannot carry the sign; the job runs it on every drive
// and negates the longitudes of a mirrored one before anything uses the fixes.
#pragma once

#include "drivers/drive.h"
#include "drivers/readers.h"

namespace navfuse {

// Every fix's longitude negated: the mend of a mirrored track.
void NegateLongitudes(Drive* drive);

// GpsHandedness(*drive); when it says mirrored, NegateLongitudes. Returns the check.
HandednessResult MendGpsHandedness(Drive* drive);

}  // namespace navfuse
