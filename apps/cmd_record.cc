// navfuse record --imu DEV --gps DEV -o DRIVE.log [--duration S] [--imu-rate HZ]
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "drivers/recorder.h"

namespace navfuse::apps {
namespace {

std::atomic<bool> g_record_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

void OnStopSignal(int) { g_record_stop.store(true); }

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

}  // namespace

void AddRecordCommand(CLI::App& app) {
  struct Flags {
    RecorderOptions options;
    int imu_rate_hz = 0;
    int imu_set_baud = 0;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  RecorderOptions& o = flags->options;
  CLI::App* sub = app.add_subcommand(
      "record", "record a VN-100 and a GPS puck from their serial ports into a drive log");
  sub->add_option("--imu", o.imu_device, "VN-100 serial device (e.g. /dev/ttyUSB0)")->required();
  sub->add_option("--gps", o.gps_device, "GPS serial device (e.g. /dev/ttyUSB1)")->required();
  sub->add_option("-o,--output", o.output_path, "drive log to write")->required();
  sub->add_option("--duration", o.duration_s, "stop after this many seconds (0: until Ctrl-C)")
      ->capture_default_str();
  sub->add_option("--imu-baud", o.imu_baud, "the VN-100's baud when opened")->capture_default_str();
  sub->add_option("--imu-rate", flags->imu_rate_hz,
                  "configure the VN-100 at start: $VNYMR output at this rate (Hz; 1, 2, 4, 5, "
                  "10, 20, 25, 40, 50, 100, 200)");
  sub->add_option("--imu-set-baud", flags->imu_set_baud,
                  "configure the VN-100 at start to switch to this baud (register 5)");
  sub->add_option("--gps-baud", o.gps.baud, "GPS baud: 4800, 9600, or 0 to try both")
      ->capture_default_str();
  sub->add_flag("--quiet", flags->quiet, "no live status line");
  sub->callback([flags]() {
    RecorderOptions options = flags->options;
    if (flags->imu_rate_hz > 0 || flags->imu_set_baud > 0) {
      options.configure_imu = true;
      options.imu_config.rate_hz = flags->imu_rate_hz;
      options.imu_config.async_type = kVnAsyncVnymr;
      options.imu_config.baud = flags->imu_set_baud;
    }
    InstallStopHandlers();
    const bool tty = isatty(STDERR_FILENO);
    const bool quiet = flags->quiet;
    auto on_status = [tty, quiet](const RecorderStatus& s) {
      if (quiet) return;
      std::fprintf(stderr, tty ? "\r\033[K%s" : "%s\n", FormatStatusLine(s).c_str());
      std::fflush(stderr);
    };
    RecorderStatus final_status;
    Status st = Record(options, g_record_stop, on_status, &final_status);
    if (!quiet && tty) std::fprintf(stderr, "\n");
    if (!st.ok()) throw CommandError{st.message(), 1};
    std::fprintf(stderr,
                 "navfuse record: %s: %zu imu and %zu gps lines in %.1f s; checksum failures "
                 "%zu/%zu; disconnects %zu/%zu\n",
                 options.output_path.c_str(), final_status.imu.lines, final_status.gps.lines,
                 final_status.elapsed_s, final_status.imu.checksum_failures,
                 final_status.gps.checksum_failures, final_status.imu.disconnects,
                 final_status.gps.disconnects);
  });
}

}  // namespace navfuse::apps
