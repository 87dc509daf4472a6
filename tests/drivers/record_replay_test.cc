// Replay a recording into pseudo-terminals and record it back: with the real `navfuse record`
// binary and with the library recorder; garbage and bad checksums, an unplugged IMU, SIGINT and
// SIGKILL.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "drivers/drive_log.h"
#include "drivers/recorder.h"
#include "drivers/recording.h"
#include "drivers/replayer.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::navfuse::testing::NavfuseBinary;
using ::navfuse::testing::SharedDataset;
using ::navfuse::testing::TempDir;

constexpr char kCirclesImu[] = "nu-s24-freecode23/circle/circle_imu.csv";
constexpr char kCirclesGps[] = "nu-s24-freecode23/circle/circle_gps.csv";

Drive ReadDrive(const std::vector<std::string>& paths) {
  Drive d;
  Status st = ReadRecordings(paths, ReadOptions(), &d);
  EXPECT_TRUE(st.ok()) << st.message();
  return d;
}

Drive RealCircles() { return ReadDrive({SharedDataset(kCirclesImu), SharedDataset(kCirclesGps)}); }

std::vector<std::string> TextsOf(const std::vector<LogLine>& lines, Stream s) {
  std::vector<std::string> out;
  for (const LogLine& l : lines)
    if (l.stream == s) out.push_back(l.text);
  return out;
}

std::vector<int64_t> TimesOf(const std::vector<LogLine>& lines, Stream s) {
  std::vector<int64_t> out;
  for (const LogLine& l : lines)
    if (l.stream == s) out.push_back(l.t_ns);
  return out;
}

// Lines the replayer wrote to a reader (in input order), optionally only those written before
// wall time `before_ns`.
std::vector<std::string> Delivered(const std::vector<LogLine>& lines, const ReplayStats& stats,
                                   Stream s, int64_t before_ns = INT64_MAX) {
  std::vector<std::string> out;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].stream == s && stats.delivered_ns[i] > 0 && stats.delivered_ns[i] < before_ns)
      out.push_back(lines[i].text);
  return out;
}

// Lines per second: the inverse slope of a straight-line fit of time against line number, so
// that a reader held up by the machine's load at the first or last line does not move it.
double RateHz(const std::vector<int64_t>& t_ns) {
  if (t_ns.size() < 2) return 0;
  const double n = static_cast<double>(t_ns.size()), mean_i = 0.5 * (n - 1);
  double mean_t = 0;
  for (int64_t t : t_ns) mean_t += (t - t_ns.front()) * 1e-9 / n;
  double sit = 0, sii = 0;
  for (size_t i = 0; i < t_ns.size(); ++i) {
    sit += (i - mean_i) * ((t_ns[i] - t_ns.front()) * 1e-9 - mean_t);
    sii += (i - mean_i) * (i - mean_i);
  }
  return sii / sit;
}

// The first `n` lines of drive `d` (the rest of the drive is not needed for a short test).
std::vector<LogLine> FirstSeconds(const Drive& d, double seconds) {
  std::vector<LogLine> out;
  if (d.lines.empty()) return out;
  const int64_t t0 = d.lines.front().t_ns;
  for (const LogLine& l : d.lines)
    if ((l.t_ns - t0) * 1e-9 < seconds) out.push_back(l);
  return out;
}

// The texts of the last IMU and the last GPS line of `lines`.
std::vector<std::string> LastTexts(const std::vector<LogLine>& lines) {
  std::vector<std::string> last;
  for (Stream s : {Stream::kImu, Stream::kGps}) {
    const std::vector<std::string> texts = TextsOf(lines, s);
    if (!texts.empty()) last.push_back(texts.back());
  }
  return last;
}

// Waits, up to 10 s, until the log at `path` holds every one of `texts` (a replay's last
// lines): what was in flight when the replay ended has been recorded. A fixed pause is too short
// on a loaded machine.
void AwaitRecorded(const std::string& path, const std::vector<std::string>& texts) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    const std::string log = ::navfuse::testing::Slurp(path);
    if (std::all_of(texts.begin(), texts.end(),
                    [&](const std::string& t) { return log.find(t) != std::string::npos; }))
      return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Plays lines on ptys at two links from its own thread.
class ReplayThread {
 public:
  ReplayThread(const std::vector<LogLine>& lines, const ReplayOptions& options,
               const std::string& imu_link, const std::string& gps_link)
      : lines_(lines) {
    open_ = replayer_.Open(imu_link, gps_link);
    EXPECT_TRUE(open_.ok()) << open_.message();
    if (open_.ok())
      thread_ = std::thread(
          [this, options] { result_ = replayer_.Play(lines_, options, stop_, &stats_); });
  }
  ~ReplayThread() {
    stop_ = true;
    Join();
  }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  void Stop() { stop_ = true; }
  const ReplayStats& stats() const { return stats_; }  // after Join()
  const Status& result() const { return result_; }

 private:
  std::vector<LogLine> lines_;
  Replayer replayer_;
  Status open_, result_;
  std::atomic<bool> stop_{false};
  ReplayStats stats_;
  std::thread thread_;
};

// Starts the navfuse binary with args; stderr (and stdout) to err_path.
pid_t Spawn(const std::vector<std::string>& args, const std::string& err_path) {
  std::vector<std::string> argv_s = {NavfuseBinary()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(err_path.c_str(), "w");
    if (f) {
      dup2(fileno(f), 2);
      dup2(fileno(f), 1);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for the process; returns its wait status, or -1 after timeout_s (then kills it).
int WaitFor(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

using ::navfuse::testing::Slurp;

bool IsConfigAnswer(const std::string& text) {
  return text.rfind("$VNWRG,", 0) == 0 || text.rfind("$VNRRG,", 0) == 0;
}

TEST(RecordReplayTest, RealCirclesThroughPtysWithTheNavfuseBinary) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  const Drive source = RealCircles();
  const double duration_s = (source.lines.back().t_ns - source.lines.front().t_ns) * 1e-9;
  ASSERT_GE(duration_s, 60.0);
  const std::vector<std::string> imu_in = TextsOf(source.lines, Stream::kImu);
  const std::vector<std::string> gps_in = TextsOf(source.lines, Stream::kGps);
  ASSERT_GT(imu_in.size(), 5000u);
  ASSERT_GT(gps_in.size(), 100u);

  TempDir dir;
  const double speed = 20;
  ReplayOptions ro;
  ro.speed = speed;
  ro.wait_timeout_s = 15;
  ReplayThread replay(source.lines, ro, dir.File("imu"), dir.File("gps"));
  const std::string log = dir.File("drive.log");
  pid_t pid = Spawn({"record", "--imu", dir.File("imu"), "--gps", dir.File("gps"), "-o", log,
                     "--imu-rate", "40", "--quiet"},
                    dir.File("record.err"));
  ASSERT_GT(pid, 0);
  replay.Join();
  ASSERT_TRUE(replay.result().ok()) << replay.result().message();
  AwaitRecorded(log, LastTexts(source.lines));
  kill(pid, SIGINT);
  int status = WaitFor(pid, 10);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(dir.File("record.err"));

  const ReplayStats& rs = replay.stats();
  EXPECT_TRUE(rs.finished);
  EXPECT_EQ(rs.imu_dropped + rs.gps_dropped, 0u);
  EXPECT_EQ(rs.imu_written, imu_in.size());
  EXPECT_EQ(rs.gps_written, gps_in.size());
  EXPECT_EQ(rs.commands_answered, 2);  // async type and rate
  EXPECT_EQ(rs.errors_answered, 0);

  const Drive rec = ReadDrive({log});
  std::vector<std::string> imu_out = TextsOf(rec.lines, Stream::kImu);
  const std::vector<std::string> gps_out = TextsOf(rec.lines, Stream::kGps);
  // The configuration echoes are in the log as received (the readers set them aside).
  const std::string text = Slurp(log);
  EXPECT_NE(text.find(" imu $VNWRG,06,14*59\n"), std::string::npos);
  EXPECT_NE(text.find(" imu $VNWRG,07,40*59\n"), std::string::npos);
  std::vector<std::string> imu_data;
  for (const auto& t : imu_out)
    if (!IsConfigAnswer(t)) imu_data.push_back(t);
  EXPECT_EQ(imu_out.size(), imu_data.size() + 2);
  EXPECT_EQ(imu_data.size(), imu_in.size());
  EXPECT_EQ(gps_out.size(), gps_in.size());
  EXPECT_TRUE(imu_data == imu_in) << "IMU sentences differ";
  EXPECT_TRUE(gps_out == gps_in) << "GPS sentences differ";

  // Rates: recorded rate x speed against the recording's own rate.
  const double imu_rate_in = RateHz(TimesOf(source.lines, Stream::kImu));
  const double gps_rate_in = RateHz(TimesOf(source.lines, Stream::kGps));
  std::vector<int64_t> imu_t;
  for (const LogLine& l : rec.lines)
    if (l.stream == Stream::kImu && !IsConfigAnswer(l.text)) imu_t.push_back(l.t_ns);
  const double imu_rate_out = RateHz(imu_t) / speed;
  const double gps_rate_out = RateHz(TimesOf(rec.lines, Stream::kGps)) / speed;
  EXPECT_NEAR(imu_rate_out / imu_rate_in, 1.0, 0.01) << imu_rate_out << " vs " << imu_rate_in;
  EXPECT_NEAR(gps_rate_out / gps_rate_in, 1.0, 0.01) << gps_rate_out << " vs " << gps_rate_in;
  // Times never go backwards in the log, across both streams.
  for (size_t i = 1; i < rec.lines.size(); ++i) ASSERT_GE(rec.lines[i].t_ns, rec.lines[i - 1].t_ns);
  std::printf(
      "[ record ] imu %zu lines %.3f Hz (source %.3f Hz), gps %zu lines %.4f Hz (source "
      "%.4f Hz), x%.0f\n",
      imu_data.size(), imu_rate_out, imu_rate_in, gps_out.size(), gps_rate_out, gps_rate_in, speed);
}

// A short synthetic-noise drive made of the real circles' first seconds with bad lines mixed in.
struct NoisyDrive {
  std::vector<LogLine> lines;
  size_t bad_checksums = 0;
  size_t garbage = 0;
};

NoisyDrive WithNoise(const std::vector<LogLine>& clean) {
  NoisyDrive n;
  for (size_t i = 0; i < clean.size(); ++i) {
    LogLine l = clean[i];
    if (i % 97 == 5) {
      // A flipped digit: the checksum no longer matches.
      size_t comma = l.text.find(',');
      l.text[comma + 2] = l.text[comma + 2] == '1' ? '2' : '1';
      ++n.bad_checksums;
    }
    n.lines.push_back(l);
    if (i % 131 == 7) {
      LogLine g = l;
      g.text = i % 2 ? "\x13\x37\xff\xfe~~ noise ~~\x7f" : "$VNYMR,-015.7";  // noise, cut line
      n.lines.push_back(g);
      ++n.garbage;
    }
  }
  return n;
}

TEST(RecordReplayTest, GarbageAndBadChecksumsAreWrittenAsReceivedAndCounted) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  const NoisyDrive noisy = WithNoise(FirstSeconds(RealCircles(), 12));
  ASSERT_GT(noisy.bad_checksums, 3u);
  ASSERT_GT(noisy.garbage, 2u);
  TempDir dir;
  ReplayOptions ro;
  ro.speed = 10;
  ro.wait_timeout_s = 10;
  ReplayThread replay(noisy.lines, ro, dir.File("imu"), dir.File("gps"));
  RecorderOptions o;
  o.imu_device = dir.File("imu");
  o.gps_device = dir.File("gps");
  o.output_path = dir.File("drive.log");
  std::atomic<bool> stop{false};
  RecorderStatus final_status;
  std::thread stopper([&] {
    replay.Join();
    AwaitRecorded(o.output_path, LastTexts(noisy.lines));
    stop = true;
  });
  Status st = Record(o, stop, {}, &final_status);
  stopper.join();
  ASSERT_TRUE(st.ok()) << st.message();

  const Drive rec = ReadDrive({o.output_path});
  EXPECT_TRUE(TextsOf(rec.lines, Stream::kImu) == TextsOf(noisy.lines, Stream::kImu));
  EXPECT_TRUE(TextsOf(rec.lines, Stream::kGps) == TextsOf(noisy.lines, Stream::kGps));
  EXPECT_EQ(final_status.imu.checksum_failures + final_status.gps.checksum_failures,
            noisy.bad_checksums);
  EXPECT_EQ(final_status.imu.unreadable + final_status.gps.unreadable, noisy.garbage);
  EXPECT_EQ(final_status.imu.lines + final_status.gps.lines, noisy.lines.size());
  EXPECT_EQ(final_status.fix_quality, 2);  // the circles were DGPS fixes
  EXPECT_EQ(final_status.satellites, 5);
  // The readers see the same rejects: the bad lines are in the log, judged later.
  EXPECT_GE(rec.rejects.size(), noisy.bad_checksums + noisy.garbage);
  const std::string line = FormatStatusLine(final_status);
  EXPECT_NE(line.find("checksum fail"), std::string::npos);
  std::printf("[ noise  ] %s\n", line.c_str());
}

TEST(RecordReplayTest, UnpluggedImuIsReopenedWhileGpsKeepsRecording) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  const std::vector<LogLine> lines = FirstSeconds(RealCircles(), 24);
  TempDir dir;
  ReplayOptions ro;
  ro.speed = 6;
  ro.wait_timeout_s = 10;
  ro.imu_unplug_at_s = 6;   // recording seconds: 1 s of wall time in
  ro.imu_unplug_for_s = 6;  // gone for 1 s of wall time
  ReplayThread replay(lines, ro, dir.File("imu"), dir.File("gps"));
  RecorderOptions o;
  o.imu_device = dir.File("imu");
  o.gps_device = dir.File("gps");
  o.output_path = dir.File("drive.log");
  o.reopen_first_backoff_s = 0.05;
  o.reopen_max_backoff_s = 0.2;
  o.status_interval_s = 0.2;
  o.configure_imu = true;  // a replugged VN-100 is configured again
  o.imu_config.rate_hz = 40;
  std::atomic<bool> stop{false};
  std::vector<RecorderStatus> seen;
  std::thread stopper([&] {
    replay.Join();
    AwaitRecorded(o.output_path, LastTexts(lines));
    stop = true;
  });
  RecorderStatus final_status;
  Status st = Record(
      o, stop, [&](const RecorderStatus& s) { seen.push_back(s); }, &final_status);
  stopper.join();
  ASSERT_TRUE(st.ok()) << st.message();

  const Drive rec = ReadDrive({o.output_path});
  const ReplayStats& rs = replay.stats();
  // GPS: every line, none dropped, and no pause longer than its own 1 s interval allows.
  EXPECT_EQ(rs.gps_dropped, 0u);
  EXPECT_TRUE(TextsOf(rec.lines, Stream::kGps) == TextsOf(lines, Stream::kGps));
  const std::vector<int64_t> gps_t = TimesOf(rec.lines, Stream::kGps);
  const std::vector<int64_t> gps_src = TimesOf(lines, Stream::kGps);
  double max_src_gap_s = 0;
  for (size_t i = 1; i < gps_src.size(); ++i)
    max_src_gap_s = std::max(max_src_gap_s, (gps_src[i] - gps_src[i - 1]) * 1e-9);
  // Scheduling slack on a loaded machine: 0.1 s, a tenth of the unplugged time.
  for (size_t i = 1; i < gps_t.size(); ++i)
    EXPECT_LT((gps_t[i] - gps_t[i - 1]) * 1e-9, max_src_gap_s / ro.speed + 0.1);
  // IMU: what reached a reader was recorded, in order; the hole is about the unplugged time.
  std::vector<std::string> imu_out;
  size_t echoes = 0;
  for (const std::string& t : TextsOf(rec.lines, Stream::kImu)) {
    if (IsConfigAnswer(t)) {
      ++echoes;
    } else {
      imu_out.push_back(t);
    }
  }
  EXPECT_EQ(echoes, 4u);
  const std::vector<std::string> imu_delivered = Delivered(lines, rs, Stream::kImu);
  EXPECT_GT(rs.imu_dropped, 200u);  // 6 s of 40 Hz
  EXPECT_LT(rs.imu_dropped, 6 * 40 + 0.3 * ro.speed * 40);
  // Lines still in the pty's buffer when the cable goes are lost, as on a real unplug; the
  // recorder reads within milliseconds, so at most 0.1 s of wall time may be in flight.
  const size_t in_flight = imu_delivered.size() - imu_out.size();
  EXPECT_LE(in_flight, static_cast<size_t>(0.1 * ro.speed * 40));
  size_t j = 0;
  for (size_t i = 0; i < imu_out.size(); ++i) {
    while (j < imu_delivered.size() && imu_delivered[j] != imu_out[i]) ++j;
    ASSERT_LT(j, imu_delivered.size()) << "IMU line " << i << " out of order or changed";
    ++j;
  }
  ASSERT_EQ(final_status.imu.gaps.size(), 1u);
  EXPECT_EQ(final_status.imu.disconnects, 1u);
  EXPECT_TRUE(final_status.imu.connected);
  EXPECT_NEAR(final_status.imu.gaps[0].length_s, ro.imu_unplug_for_s / ro.speed, 0.3);
  EXPECT_EQ(final_status.gps.disconnects, 0u);
  EXPECT_EQ(rs.commands_answered, 4);  // type and rate, at the start and after the replug
  EXPECT_EQ(rs.errors_answered, 0);
  bool saw_lost = false;
  for (const RecorderStatus& s : seen) saw_lost = saw_lost || !s.imu.connected;
  EXPECT_TRUE(saw_lost) << "the status never showed the IMU lost";
  const std::string text = Slurp(o.output_path);
  EXPECT_NE(text.find("# imu lost at "), std::string::npos);
  EXPECT_NE(text.find("# gap imu from "), std::string::npos);
  std::printf(
      "[ unplug ] imu gap %.3f s, %zu imu lines not delivered, %zu in flight, %zu "
      "recorded, gps %zu\n",
      final_status.imu.gaps[0].length_s, rs.imu_dropped, in_flight, imu_out.size(), gps_t.size());
}

// Records with the binary, kills it mid-replay with `sig`; returns what the checks need.
struct KillRun {
  std::vector<LogLine> lines;
  ReplayStats stats;
  int64_t kill_ns = 0;
  int wait_status = 0;
  std::string log, log_text;
};

void RunAndKill(int sig, const TempDir& dir, KillRun* run) {
  run->lines = FirstSeconds(RealCircles(), 60);
  ReplayOptions ro;
  ro.speed = 15;
  ro.wait_timeout_s = 10;
  run->log = dir.File("drive.log");
  ReplayThread replay(run->lines, ro, dir.File("imu"), dir.File("gps"));
  pid_t pid = Spawn(
      {"record", "--imu", dir.File("imu"), "--gps", dir.File("gps"), "-o", run->log, "--quiet"},
      dir.File("record.err"));
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  run->kill_ns = RealtimeNowNs();
  kill(pid, sig);
  run->wait_status = WaitFor(pid, 10);
  replay.Join();
  run->stats = replay.stats();
  run->log_text = Slurp(run->log);
}

// Every line of `got` is the same line of `want`, and `got` holds all of `must`.
void ExpectPrefix(const std::vector<std::string>& got, const std::vector<std::string>& want,
                  size_t must) {
  ASSERT_LE(got.size(), want.size());
  EXPECT_GE(got.size(), must);
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << "line " << i;
}

TEST(RecordReplayTest, SigintLeavesACompleteFile) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  TempDir dir;
  KillRun run;
  RunAndKill(SIGINT, dir, &run);
  ASSERT_TRUE(WIFEXITED(run.wait_status) && WEXITSTATUS(run.wait_status) == 0)
      << Slurp(dir.File("record.err"));
  ASSERT_FALSE(run.log_text.empty());
  EXPECT_EQ(run.log_text.back(), '\n');
  const Drive rec = ReadDrive({run.log});
  EXPECT_TRUE(rec.rejects.empty()) << rec.rejects.front().reason;
  // Everything the replayer had written up to the signal is there.
  for (Stream s : {Stream::kImu, Stream::kGps}) {
    const auto before = Delivered(run.lines, run.stats, s, run.kill_ns - 20'000'000);
    ExpectPrefix(TextsOf(rec.lines, s), Delivered(run.lines, run.stats, s), before.size());
  }
  // And the replayer saw the reader go: the rest had nobody to go to.
  EXPECT_GT(run.stats.imu_dropped, 0u);
  std::printf("[ sigint ] %zu imu + %zu gps lines, %zu imu not read after the signal\n",
              TextsOf(rec.lines, Stream::kImu).size(), TextsOf(rec.lines, Stream::kGps).size(),
              run.stats.imu_dropped);
}

TEST(RecordReplayTest, SigkillLosesAtMostTheLastSecond) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  TempDir dir;
  KillRun run;
  RunAndKill(SIGKILL, dir, &run);
  ASSERT_TRUE(WIFSIGNALED(run.wait_status) && WTERMSIG(run.wait_status) == SIGKILL);
  const Drive rec = ReadDrive({run.log});  // parses
  size_t lost_last_second = 0;
  for (Stream s : {Stream::kImu, Stream::kGps}) {
    const auto before = Delivered(run.lines, run.stats, s, run.kill_ns - 1'000'000'000);
    const auto all_before_kill = Delivered(run.lines, run.stats, s, run.kill_ns);
    const auto got = TextsOf(rec.lines, s);
    ExpectPrefix(got, Delivered(run.lines, run.stats, s), before.size());
    lost_last_second += all_before_kill.size() - std::min(all_before_kill.size(), got.size());
  }
  std::printf("[ sigkill] %zu lines recorded, %zu written before the kill were lost\n",
              rec.lines.size(), lost_last_second);
}

TEST(RecordReplayTest, DurationEndsTheRecording) {
  NAVFUSE_REQUIRE_DATASET(kCirclesImu);
  TempDir dir;
  ReplayOptions ro;
  ro.wait_timeout_s = 10;
  ReplayThread replay(FirstSeconds(RealCircles(), 30), ro, dir.File("imu"), dir.File("gps"));
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  int rc = ::navfuse::testing::RunCommand(NavfuseBinary() + " record --imu " + dir.File("imu") +
                                              " --gps " + dir.File("gps") + " -o " +
                                              dir.File("d.log") + " --duration 1.5",
                                          &out);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  replay.Stop();
  EXPECT_EQ(rc, 0) << out;
  EXPECT_GE(took, 1.5);
  EXPECT_LT(took, 4.0);
  const Drive rec = ReadDrive({dir.File("d.log")});
  // 1.5 s of a 40 Hz IMU played at its own speed.
  EXPECT_NEAR(static_cast<double>(TextsOf(rec.lines, Stream::kImu).size()), 60, 6);
  EXPECT_NE(out.find("imu"), std::string::npos);  // the status line went to stderr
}

TEST(RecordReplayTest, RecordNamesAMissingDeviceAndAVn100Error) {
  TempDir dir;
  std::string out;
  int rc =
      ::navfuse::testing::RunCommand(NavfuseBinary() + " record --imu /nonexistent/imu --gps " +
                                         dir.File("gps") + " -o " + dir.File("x.log"),
                                     &out);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("/nonexistent/imu"), std::string::npos) << out;

  // An output rate the sensor does not have: the emulated VN-100 answers $VNERR,07.
  std::vector<LogLine> lines;
  for (int i = 0; i < 400; ++i)
    lines.push_back(LogLine{int64_t{1700000000} * 1000000000 + int64_t{i} * 25'000'000,
                            i % 40 ? Stream::kImu : Stream::kGps,
                            i % 40 ? WithChecksum("$VNYMR,1,2,3") : WithChecksum("$GPGGA,1")});
  ReplayOptions ro;
  ro.wait_timeout_s = 10;
  ro.speed = 4;
  ReplayThread replay(lines, ro, dir.File("imu"), dir.File("gps"));
  rc = ::navfuse::testing::RunCommand(NavfuseBinary() + " record --imu " + dir.File("imu") +
                                          " --gps " + dir.File("gps") + " -o " + dir.File("y.log") +
                                          " --imu-rate 33 --quiet",
                                      &out);
  replay.Stop();
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("invalid parameter"), std::string::npos) << out;
  EXPECT_NE(out.find("register 7"), std::string::npos) << out;
}

}  // namespace
}  // namespace navfuse
