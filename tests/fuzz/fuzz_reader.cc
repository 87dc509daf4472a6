// libFuzzer target: the whole input as a file given to ReadRecordings, so that detection by
// content and every reader behind it see arbitrary bytes. NAVFUSE_FUZZ_FORMAT (a compile
// definition, 0..7) picks a prefix that steers the input into one format (a drive log's first line,
// a ROS bag header, the MCAP magic, ...) and a file name suffix. The prefix lives here, not in
// CMake, because CMake drops definitions that contain '#'.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "drivers/recording.h"

#ifndef NAVFUSE_FUZZ_FORMAT
#define NAVFUSE_FUZZ_FORMAT 0
#endif

namespace {

struct Steer {
  const char* prefix;
  size_t prefix_size;
  const char* suffix;
};
#define NAVFUSE_STEER(p, s) \
  { p, sizeof(p) - 1, s }
constexpr Steer kSteer[] = {
    NAVFUSE_STEER("", ".dat"),                         // 0: anything
    NAVFUSE_STEER("# navfuse drive log 1\n", ".log"),  // 1
    NAVFUSE_STEER("", ".txt"),                         // 2: NMEA / VN-100 text
    NAVFUSE_STEER("", ".csv"),                         // 3
    NAVFUSE_STEER("#ROSBAG V2.0\n", ".bag"),           // 4
    NAVFUSE_STEER("\x89MCAP0\r\n", ".mcap"),           // 5
    NAVFUSE_STEER("SQLite format 3\0", ".db3"),        // 6
    NAVFUSE_STEER("", ".mat"),                         // 7
};
#undef NAVFUSE_STEER
constexpr Steer kThis = kSteer[NAVFUSE_FUZZ_FORMAT];

// A private folder, so that nothing else in /tmp (a metadata.yaml, say) is read beside it.
// Never freed: the exit handler that removes it runs after static destructors.
const std::string& Dir() {
  static const std::string* dir = [] {
    auto* d = new std::string("/tmp/navfuse_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(*d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(Dir(), ec);
    });
    return d;
  }();
  return *dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = Dir() + "/input" + kThis.suffix;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(kThis.prefix, 1, kThis.prefix_size, f);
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
