// Plays a recording back as devices (`navfuse replay`): two pseudo-terminals, linked at the
// paths the user gives, emit the recorded lines with the recording's own timing (scaled by
// speed). The IMU side answers VN-100 configuration commands like the sensor does (echo with
// checksum, $VNERR for bad ones); an async output type other than VNYMR silences it, as on the
// sensor. The recorded rate is kept whatever rate is written (a recording cannot be resampled
// honestly), and the baud is accepted and ignored (ptys have none).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "drivers/vn100_driver.h"

namespace navfuse {

struct ReplayOptions {
  double speed = 1.0;            // 2 plays twice as fast
  bool wait_for_readers = true;  // start the clock once both links have been opened
  double wait_timeout_s = 0;     // give up waiting after this long, seconds; 0: wait forever
  bool answer_vn100 = true;      // answer commands written to the IMU pty
  // An unplugged IMU cable: at this recording time (seconds after the first line) the IMU pty
  // goes away (link removed, pty closed); after imu_unplug_for_s of recording time a new pty
  // appears at the same link. Negative: never.
  double imu_unplug_at_s = -1;
  double imu_unplug_for_s = 0;
  double progress_interval_s = 1.0;  // seconds between progress callbacks
  // After the last line the ptys stay open this long (seconds), so the reader gets what is
  // still in their buffers: closing a pty throws its unread bytes away.
  double linger_s = 0.5;
};

struct ReplayStats {
  size_t imu_written = 0, gps_written = 0;
  size_t imu_dropped = 0, gps_dropped = 0;  // nobody had the link open, or it was unplugged
  size_t imu_silenced = 0;                  // async output switched off by a command
  int commands_answered = 0;
  int errors_answered = 0;
  double played_s = 0;  // recording seconds played so far
  double wall_s = 0;    // since the clock started
  bool finished = false;
  // Per input line (in the order given): the wall time (CLOCK_REALTIME ns) it was written to a
  // reader, 0 if it was not.
  std::vector<int64_t> delivered_ns;
};

class Replayer {
 public:
  Replayer() = default;
  ~Replayer();
  Replayer(const Replayer&) = delete;
  Replayer& operator=(const Replayer&) = delete;

  // Creates both ptys and the links (an existing symlink is replaced; any other file is not).
  Status Open(const std::string& imu_link, const std::string& gps_link);
  // Plays the lines (sorted by time, stably) until the end or *stop. Blocks.
  Status Play(const std::vector<LogLine>& lines, const ReplayOptions& options,
              const std::atomic<bool>& stop, ReplayStats* stats,
              const std::function<void(const ReplayStats&)>& on_progress = {});
  // Removes the links and closes the ptys (also done by the destructor).
  void Close();

  const std::string& imu_pty() const { return imu_.slave; }
  const std::string& gps_pty() const { return gps_.slave; }
  const Vn100Emulator& emulator() const { return emulator_; }

 private:
  struct Pty {
    int master = -1;
    std::string slave;  // /dev/pts/N
    std::string link;
    std::string pending;  // bytes of an unfinished command line
  };
  static Status OpenPty(Pty* pty);
  static void ClosePty(Pty* pty);
  bool HasReader(const Pty& pty) const;
  // Reads what the host wrote; answers IMU commands.
  void Service(Pty* pty, bool answer);
  // Waits until wall time `until_ns`, servicing both ptys.
  void ServiceUntil(int64_t until_ns, const ReplayOptions& options);
  bool WriteLine(Pty* pty, const std::string& text);

  Pty imu_, gps_;
  Vn100Emulator emulator_;
  ReplayStats* stats_ = nullptr;
};

}  // namespace navfuse
