// navfuse replay DRIVE.log --imu-link PATH --gps-link PATH [--speed X]
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "drivers/replayer.h"

namespace navfuse::apps {
namespace {

std::atomic<bool> g_replay_stop{false};

void OnStopSignal(int) { g_replay_stop.store(true); }

}  // namespace

void AddReplayCommand(CLI::App& app) {
  struct Flags {
    InputFlags input;
    std::string imu_link, gps_link;
    ReplayOptions options;
    bool no_wait = false;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* sub = app.add_subcommand(
      "replay", "play a recording back as a VN-100 and a GPS puck on pseudo-terminals");
  AddInputOptions(sub, &flags->input);
  sub->add_option("--imu-link", flags->imu_link, "path to link the emulated VN-100 at")->required();
  sub->add_option("--gps-link", flags->gps_link, "path to link the emulated GPS at")->required();
  sub->add_option("--speed", flags->options.speed, "playback speed (2: twice as fast)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--no-wait", flags->no_wait,
                "start playing at once instead of when both links have been opened");
  sub->add_flag("--quiet", flags->quiet, "no live status line");
  sub->callback([flags]() {
    Drive drive = ReadInputs(flags->input);
    if (drive.lines.empty()) throw CommandError{"replay: the recording holds no lines", 1};
    ReplayOptions options = flags->options;
    options.wait_for_readers = !flags->no_wait;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    Replayer replayer;
    Status st = replayer.Open(flags->imu_link, flags->gps_link);
    if (!st.ok()) throw CommandError{st.message(), 1};
    const double total_s = (drive.lines.back().t_ns - drive.lines.front().t_ns) * 1e-9;
    std::fprintf(stderr, "navfuse replay: imu %s -> %s, gps %s -> %s, %.1f s at x%g%s\n",
                 flags->imu_link.c_str(), replayer.imu_pty().c_str(), flags->gps_link.c_str(),
                 replayer.gps_pty().c_str(), total_s, options.speed,
                 options.wait_for_readers ? " (waiting for both links to be opened)" : "");
    const bool tty = isatty(STDERR_FILENO);
    const bool quiet = flags->quiet;
    auto on_progress = [tty, quiet, total_s](const ReplayStats& s) {
      if (quiet) return;
      std::fprintf(stderr,
                   tty ? "\r\033[K%.1f/%.1f s | imu %zu gps %zu | no reader %zu/%zu | commands "
                         "%d (errors %d)"
                       : "%.1f/%.1f s | imu %zu gps %zu | no reader %zu/%zu | commands %d "
                         "(errors %d)\n",
                   s.played_s, total_s, s.imu_written, s.gps_written, s.imu_dropped, s.gps_dropped,
                   s.commands_answered, s.errors_answered);
      std::fflush(stderr);
    };
    ReplayStats stats;
    st = replayer.Play(drive.lines, options, g_replay_stop, &stats, on_progress);
    if (!quiet && tty) std::fprintf(stderr, "\n");
    replayer.Close();
    if (!st.ok()) throw CommandError{st.message(), 1};
  });
}

}  // namespace navfuse::apps
