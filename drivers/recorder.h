// Records a VN-100 and a GPS puck into one drive log (`navfuse record`).
//
// One reader thread per device, so that one device's trouble (a baud search, a reconfiguration,
// an unplugged cable) never holds up the other. Each line is stamped with CLOCK_REALTIME when
// its last byte was read, written as received (garbage and bad checksums included: the readers
// judge lines later) under one lock, flushed per line and fsync'ed about once a second. A device
// that goes away is reopened with a growing backoff; the gap goes into the log as a comment and
// into the status.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/nmea_gps_driver.h"
#include "drivers/status.h"
#include "drivers/vn100_driver.h"

namespace navfuse {

struct RecorderOptions {
  std::string imu_device;  // e.g. /dev/ttyUSB0, or a `navfuse replay` link
  std::string gps_device;
  std::string output_path;     // the drive log
  int imu_baud = 115200;       // the VN-100's baud when opened (its factory default)
  bool configure_imu = false;  // write imu_config at start and after every reopen
  Vn100Config imu_config;
  NmeaGpsOptions gps;                   // gps.baud 0: try 4800 and 9600
  double duration_s = 0;                // stop after this many seconds; 0: until the stop flag
  double fsync_interval_s = 1.0;        // seconds between fsyncs of the log
  double poll_interval_s = 0.1;         // seconds; how often threads look at the stop flag
  double reopen_first_backoff_s = 0.1;  // first wait before reopening a lost device, seconds
  double reopen_max_backoff_s = 1.0;    // the wait doubles up to this, seconds
  double status_interval_s = 1.0;       // seconds between status callbacks
};

struct StreamStatus {
  std::string device;
  bool connected = false;
  size_t lines = 0;              // lines written to the log
  size_t sentences = 0;          // lines ParseSentence accepted
  size_t checksum_failures = 0;  // a sentence whose "*CS" does not match
  size_t unreadable = 0;         // other lines the readers will reject (garbage, cut lines)
  double rate_hz = 0;            // lines per second over the last status interval
  size_t disconnects = 0;
  std::vector<TimeGap> gaps;  // closed gaps (start: when the loss was seen)
  double gap_total_s = 0;     // closed gaps plus the open one
  double lost_since_s = 0;    // Unix seconds when the open gap began; 0 when connected
  std::string last_error;     // why it was lost, or why it could not be configured
};

struct RecorderStatus {
  double elapsed_s = 0;
  StreamStatus imu, gps;
  int fix_quality = -1;  // from the last GGA; -1 before any
  int satellites = -1;
  double hdop = kNaN;
  int gps_baud = 0;  // the baud the GPS was found at
  std::string write_error;
};

// "imu 40.0 Hz 1234 | gps 1.0 Hz fix 2 sats 5 hdop 2.0 | cksum 0/0 | bad 0/0 | imu LOST 2.1 s"
std::string FormatStatusLine(const RecorderStatus& status);

// Records until *stop becomes true, duration_s passes, or the log cannot be written. Both devices
// must open at the start (a wrong path is an error); afterwards losses are survived. on_status
// (may be empty) is called from the calling thread every status_interval_s. *final_status (may
// be null) receives the last status.
Status Record(const RecorderOptions& options, const std::atomic<bool>& stop,
              const std::function<void(const RecorderStatus&)>& on_status,
              RecorderStatus* final_status = nullptr);

}  // namespace navfuse
