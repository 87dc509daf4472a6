#include "estimator/screening/handedness.h"

namespace navfuse {

HandednessResult MendGpsHandedness(Drive* drive) {
  const HandednessResult check = GpsHandedness(*drive);
  if (check.mirrored)
    for (GpsFix& f : drive->gps) f.lon_deg = -f.lon_deg;
  return check;
}

}  // namespace navfuse
