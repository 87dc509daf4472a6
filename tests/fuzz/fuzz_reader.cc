// libFuzzer target: the whole input as a file given to ReadRecordings, so that detection by
// content and every reader behind it see arbitrary bytes. NAVFUSE_FUZZ_PREFIX (a compile
// definition) is prepended to steer the input into one format (a ROS bag header, the MCAP or
// SQLite magic, a drive log header, ...).
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "drivers/recording.h"

#ifndef NAVFUSE_FUZZ_PREFIX
#define NAVFUSE_FUZZ_PREFIX ""
#endif
#ifndef NAVFUSE_FUZZ_SUFFIX
#define NAVFUSE_FUZZ_SUFFIX ".dat"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      "/tmp/navfuse_fuzz_" + std::to_string(getpid()) + NAVFUSE_FUZZ_SUFFIX;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  static const std::string prefix(NAVFUSE_FUZZ_PREFIX, sizeof(NAVFUSE_FUZZ_PREFIX) - 1);
  std::fwrite(prefix.data(), 1, prefix.size(), f);
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  navfuse::Drive d;
  navfuse::Status st = navfuse::ReadRecordings({path}, navfuse::ReadOptions{}, &d);
  if (st.ok()) {
    // Never NaN or infinity in what is accepted.
    for (const auto& s : d.imu) {
      if (!std::isfinite(s.t_s) || !s.gyro_rad_s.allFinite() || !s.accel_m_s2.allFinite() ||
          !s.mag_gauss.allFinite())
        __builtin_trap();
    }
    for (const auto& g : d.gps) {
      if (!std::isfinite(g.t_s) || !std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg))
        __builtin_trap();
    }
  }
  return 0;
}
