// Repeated GPS lines: bag exports that published each fix several times hold its GGA (and RMC)
// once per copy. The readers already count each fix once (DriveBuilder drops the repeated
// fixes); this takes the copies out of the lines a drive log is written from.
#pragma once

#include <cstddef>

#include "drivers/drive.h"

namespace navfuse {

// Seconds of receive time within which a GGA or RMC line with the fix time and position of a
// line before it is that fix again (DriveBuilder's window for repeated fixes).
constexpr double kRepeatedFixWindowS = 3.0;

// Removes from d->lines every GGA/RMC line whose fix time and position (and sentence type) are
// those of a GPS line kept within kRepeatedFixWindowS before it; comment positions follow.
// Returns how many lines were removed.
size_t DropRepeatedGpsLines(Drive* d);

}  // namespace navfuse
