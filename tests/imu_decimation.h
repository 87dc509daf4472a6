// A recording's IMU as a driver left at a lower rate would have logged it: every nth sample
// (and every nth IMU line of the log) kept, the GPS untouched. In memory: the real recordings
// are never copied.
#pragma once

#include <cstddef>
#include <vector>

#include "drivers/drive.h"

namespace navfuse::testing {

inline Drive KeepEveryNthImuSample(const Drive& drive, size_t n) {
  Drive d = drive;
  d.imu.clear();
  for (size_t i = 0; i < drive.imu.size(); i += n) d.imu.push_back(drive.imu[i]);
  d.lines.clear();
  size_t k = 0;
  for (const LogLine& l : drive.lines)
    if (l.stream != Stream::kImu || k++ % n == 0) d.lines.push_back(l);
  return d;
}

}  // namespace navfuse::testing
