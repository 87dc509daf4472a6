#include "estimator/screening/handedness.h"

namespace navfuse {

void NegateLongitudes(Drive* drive) {
  for (GpsFix& f : drive->gps) f.lon_deg = -f.lon_deg;
}

HandednessResult MendGpsHandedness(Drive* drive) {
  const HandednessResult check = GpsHandedness(*drive);
  if (check.mirrored) NegateLongitudes(drive);
  return check;
}

}  // namespace navfuse
