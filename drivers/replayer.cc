#include "drivers/replayer.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <numeric>

#include "drivers/serial_port.h"

namespace navfuse {
namespace {

Status Errno(const std::string& what) { return Status::Error(what + ": " + std::strerror(errno)); }

// Replaces a symlink at `link` (left over from an earlier replay); refuses anything else.
Status MakeLink(const std::string& target, const std::string& link) {
  struct stat st;
  if (lstat(link.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode))
      return Status::Error(link + ": exists and is not a symlink; not replacing it");
    if (unlink(link.c_str()) != 0) return Errno("cannot replace " + link);
  }
  if (symlink(target.c_str(), link.c_str()) != 0) return Errno("cannot link " + link);
  return Status::Ok();
}

}  // namespace

Replayer::~Replayer() { Close(); }

Status Replayer::OpenPty(Pty* pty) {
  int m = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (m < 0) return Errno("posix_openpt");
  if (grantpt(m) != 0 || unlockpt(m) != 0) {
    ::close(m);
    return Errno("grantpt/unlockpt");
  }
  const char* name = ptsname(m);
  if (!name) {
    ::close(m);
    return Errno("ptsname");
  }
  fcntl(m, F_SETFL, fcntl(m, F_GETFL) | O_NONBLOCK);
  // Open the slave once ourselves: raw mode from the start (no echo of our own output back to
  // us, no CR/LF translation), and after we close it the master reports POLLHUP until a reader
  // opens it, which is how we see whether anyone listens.
  int s = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (s < 0) {
    ::close(m);
    return Errno(std::string("cannot open ") + name);
  }
  termios tio;
  if (tcgetattr(s, &tio) == 0) {
    cfmakeraw(&tio);
    tcsetattr(s, TCSANOW, &tio);
  }
  ::close(s);
  pty->master = m;
  pty->slave = name;
  pty->pending.clear();
  Status st = MakeLink(pty->slave, pty->link);
  if (!st.ok()) ClosePty(pty);
  return st;
}

void Replayer::ClosePty(Pty* pty) {
  if (pty->master >= 0) ::close(pty->master);
  pty->master = -1;
  if (!pty->link.empty()) {
    // Only remove the link if it still points at our pty.
    char buf[256];
    ssize_t n = readlink(pty->link.c_str(), buf, sizeof buf - 1);
    if (n > 0 && std::string(buf, static_cast<size_t>(n)) == pty->slave) unlink(pty->link.c_str());
  }
}

Status Replayer::Open(const std::string& imu_link, const std::string& gps_link) {
  Close();
  imu_.link = imu_link;
  gps_.link = gps_link;
  Status st = OpenPty(&imu_);
  if (!st.ok()) return st;
  st = OpenPty(&gps_);
  if (!st.ok()) ClosePty(&imu_);
  return st;
}

void Replayer::Close() {
  ClosePty(&imu_);
  ClosePty(&gps_);
}

bool Replayer::HasReader(const Pty& pty) const {
  if (pty.master < 0) return false;
  pollfd p{pty.master, POLLOUT, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return !(p.revents & POLLHUP);
}

void Replayer::Service(Pty* pty, bool answer) {
  if (pty->master < 0) return;
  char buf[1024];
  while (true) {
    ssize_t n = ::read(pty->master, buf, sizeof buf);
    if (n <= 0) break;
    if (!answer) continue;  // the GPS takes no commands; drain so the host never blocks
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buf[i];
      if (c != '\r' && c != '\n') {
        if (pty->pending.size() < 512) pty->pending.push_back(c);
        continue;
      }
      if (pty->pending.empty()) continue;
      std::string reply = emulator_.Answer(pty->pending);
      pty->pending.clear();
      if (!reply.empty()) WriteLine(pty, reply);
    }
  }
  if (stats_) {
    stats_->commands_answered = emulator_.commands_answered();
    stats_->errors_answered = emulator_.errors_answered();
  }
}

void Replayer::ServiceUntil(int64_t until_ns, const ReplayOptions& options) {
  while (true) {
    const int64_t left_ns = until_ns - RealtimeNowNs();
    pollfd p[2] = {{imu_.master, POLLIN, 0}, {gps_.master, POLLIN, 0}};
    int timeout_ms = left_ns <= 0 ? 0 : static_cast<int>(std::min<int64_t>(left_ns / 1000000, 50));
    // Sub-millisecond waits: poll cannot do them, and lines are due at up to a few kHz.
    if (left_ns > 0 && timeout_ms == 0) {
      usleep(static_cast<useconds_t>(left_ns / 1000));
    } else {
      ::poll(p, 2, timeout_ms);
    }
    Service(&imu_, options.answer_vn100);
    Service(&gps_, false);
    if (RealtimeNowNs() >= until_ns) return;
  }
}

bool Replayer::WriteLine(Pty* pty, const std::string& text) {
  if (!HasReader(*pty)) return false;
  const std::string bytes = text + "\r\n";
  size_t done = 0;
  const int64_t deadline = RealtimeNowNs() + 1000000000LL;
  while (done < bytes.size()) {
    ssize_t n = ::write(pty->master, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
    // The reader is slow: wait a little, but never forever (a real device would just drop).
    if (RealtimeNowNs() > deadline || !HasReader(*pty)) return done > 0;
    pollfd p{pty->master, POLLOUT, 0};
    ::poll(&p, 1, 10);
  }
  return true;
}

Status Replayer::Play(const std::vector<LogLine>& lines, const ReplayOptions& options,
                      const std::atomic<bool>& stop, ReplayStats* stats,
                      const std::function<void(const ReplayStats&)>& on_progress) {
  if (imu_.master < 0 || gps_.master < 0) return Status::Error("replay: ptys are not open");
  if (!(options.speed > 0)) return Status::Error("replay: speed must be positive");
  ReplayStats local;
  if (!stats) stats = &local;
  *stats = ReplayStats();
  stats->delivered_ns.assign(lines.size(), 0);
  stats_ = stats;
  if (lines.empty()) {
    stats->finished = true;
    return Status::Ok();
  }
  std::vector<size_t> order(lines.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return lines[a].t_ns < lines[b].t_ns; });

  if (options.wait_for_readers) {
    const int64_t give_up =
        options.wait_timeout_s > 0
            ? RealtimeNowNs() + static_cast<int64_t>(options.wait_timeout_s * 1e9)
            : INT64_MAX;
    while (!(HasReader(imu_) && HasReader(gps_))) {
      if (stop.load()) return Status::Ok();
      if (RealtimeNowNs() > give_up)
        return Status::Error("replay: nobody opened " + imu_.link + " and " + gps_.link +
                             " within " + std::to_string(options.wait_timeout_s) + " s");
      ServiceUntil(RealtimeNowNs() + 10000000, options);
    }
  }

  const int64_t t0 = lines[order.front()].t_ns;
  const int64_t wall0 = RealtimeNowNs();
  auto wall_of = [&](double rec_s) {
    return wall0 + static_cast<int64_t>(rec_s / options.speed * 1e9);
  };
  const bool unplug = options.imu_unplug_at_s >= 0;
  bool unplugged = false, replugged = false;
  int64_t next_progress = wall0 + static_cast<int64_t>(options.progress_interval_s * 1e9);
  Status result = Status::Ok();

  for (size_t k = 0; k < order.size() && !stop.load(); ++k) {
    const LogLine& line = lines[order[k]];
    const double rec_s = (line.t_ns - t0) * 1e-9;
    // The unplug and replug happen at their own moments, between lines.
    if (unplug && !unplugged && rec_s >= options.imu_unplug_at_s) {
      ServiceUntil(wall_of(options.imu_unplug_at_s), options);
      ClosePty(&imu_);
      unplugged = true;
    }
    const double replug_s = options.imu_unplug_at_s + options.imu_unplug_for_s;
    if (unplugged && !replugged && rec_s >= replug_s) {
      ServiceUntil(wall_of(replug_s), options);
      result = OpenPty(&imu_);
      if (!result.ok()) break;
      replugged = true;
    }
    ServiceUntil(wall_of(rec_s), options);
    const bool is_imu = line.stream == Stream::kImu;
    bool ok = false;
    if (is_imu && emulator_.async_type() != kVnAsyncVnymr) {
      ++stats->imu_silenced;
    } else {
      ok = WriteLine(is_imu ? &imu_ : &gps_, line.text);
      if (ok)
        ++(is_imu ? stats->imu_written : stats->gps_written);
      else
        ++(is_imu ? stats->imu_dropped : stats->gps_dropped);
    }
    const int64_t now = RealtimeNowNs();
    stats->delivered_ns[order[k]] = ok ? now : 0;
    stats->played_s = rec_s;
    stats->wall_s = (now - wall0) * 1e-9;
    if (on_progress && now >= next_progress) {
      on_progress(*stats);
      next_progress = now + static_cast<int64_t>(options.progress_interval_s * 1e9);
    }
  }
  if (result.ok() && !stop.load())
    ServiceUntil(RealtimeNowNs() + static_cast<int64_t>(options.linger_s * 1e9), options);
  stats->finished = result.ok() && !stop.load();
  stats->wall_s = (RealtimeNowNs() - wall0) * 1e-9;
  if (on_progress) on_progress(*stats);
  stats_ = nullptr;
  return result;
}

}  // namespace navfuse
