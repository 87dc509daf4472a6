#include "drivers/recorder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>
#include <variant>

#include "drivers/drive_log.h"
#include "drivers/sentences.h"

namespace navfuse {
namespace {

double NowS() { return RealtimeNowNs() * 1e-9; }

// What a stream thread needs from its device, so that both run the same loop.
class Device {
 public:
  virtual ~Device() = default;
  // After (re)opening: configure or find the baud; lines read meanwhile go to *received.
  virtual Status Prepare(std::vector<ReceivedLine>* received) = 0;
  virtual Status Reopen() = 0;
  virtual ReadOutcome Read(double timeout_s, std::vector<ReceivedLine>* out,
                           std::string* error) = 0;
  virtual bool is_open() = 0;
  virtual void Close() = 0;
};

class ImuDevice : public Device {
 public:
  explicit ImuDevice(const RecorderOptions& o) : options_(o), driver_(&port_) {}
  Status Open() {
    SerialOptions so;
    so.baud = options_.imu_baud;
    driver_.reader().Reset();
    Status st = port_.Open(options_.imu_device, so);
    return st.ok() ? st : Status::Error("IMU: " + st.message());
  }
  Status Prepare(std::vector<ReceivedLine>* received) override {
    if (!options_.configure_imu) return Status::Ok();
    return driver_.Configure(options_.imu_config, received);
  }
  // A replugged VN-100 is back at the baud it boots with, so start from imu_baud again.
  Status Reopen() override { return Open(); }
  ReadOutcome Read(double timeout_s, std::vector<ReceivedLine>* out, std::string* error) override {
    return driver_.reader().ReadLines(timeout_s, out, error);
  }
  bool is_open() override { return port_.is_open(); }
  void Close() override { port_.Close(); }
  int baud() const { return port_.baud(); }

 private:
  const RecorderOptions& options_;
  SerialPort port_;
  Vn100Driver driver_;
};

class GpsDevice : public Device {
 public:
  explicit GpsDevice(const RecorderOptions& o) : options_(o) {}
  Status Open() { return driver_.Open(options_.gps_device, options_.gps); }
  Status Prepare(std::vector<ReceivedLine>* received) override { return driver_.Detect(received); }
  Status Reopen() override { return driver_.Reopen(); }
  ReadOutcome Read(double timeout_s, std::vector<ReceivedLine>* out, std::string* error) override {
    return driver_.ReadLines(timeout_s, out, error);
  }
  bool is_open() override { return driver_.port().is_open(); }
  void Close() override { driver_.Close(); }
  int baud() const { return driver_.baud(); }

 private:
  const RecorderOptions& options_;
  NmeaGpsDriver driver_;
};

class Session {
 public:
  explicit Session(const RecorderOptions& options)
      : options_(options), imu_(options), gps_(options) {
    status_.imu.device = options.imu_device;
    status_.gps.device = options.gps_device;
  }

  Status Start();
  void StreamLoop(Stream stream, Device* device, bool prepared);
  void Stop() { quit_ = true; }
  bool quit() const { return quit_; }
  RecorderStatus Snapshot(double dt_s);
  Status Finish();
  // Closes and removes the log of a recording that never started.
  void Abandon();
  // The IMU's first configuration: 0 pending, 1 done (or not asked for), 2 failed.
  int first_prepare() const { return first_prepare_; }
  std::string first_prepare_error() {
    std::lock_guard<std::mutex> lock(mu_);
    return first_prepare_error_;
  }
  GpsDevice& gps() { return gps_; }
  ImuDevice& imu() { return imu_; }

 private:
  StreamStatus& Of(Stream s) { return s == Stream::kImu ? status_.imu : status_.gps; }
  void Write(Stream stream, std::vector<ReceivedLine>* lines);
  void Note(const std::string& comment);
  void Lost(Stream stream, const std::string& error);
  void Found(Stream stream);
  void Judge(Stream stream, const std::string& text, StreamStatus* st);
  void SleepUnlessQuit(double seconds);
  bool status_ok() {
    std::lock_guard<std::mutex> lock(mu_);
    return status_.write_error.empty() && first_prepare_ != 2;
  }

  const RecorderOptions& options_;
  ImuDevice imu_;
  GpsDevice gps_;
  std::atomic<bool> quit_{false};
  std::atomic<int> first_prepare_{0};
  std::mutex mu_;  // guards everything below
  std::string first_prepare_error_;
  DriveLogWriter writer_;
  RecorderStatus status_;
  int64_t last_t_ns_ = 0;
  size_t imu_lines_at_tick_ = 0, gps_lines_at_tick_ = 0;
};

Status Session::Start() {
  char header[512];
  std::snprintf(header, sizeof header,
                "recorded by navfuse record: imu %s at %d baud%s, gps %s (%s); receive times "
                "are CLOCK_REALTIME at each line's last byte",
                options_.imu_device.c_str(), options_.imu_baud,
                options_.configure_imu ? " (configured)" : "", options_.gps_device.c_str(),
                options_.gps.baud > 0 ? (std::to_string(options_.gps.baud) + " baud").c_str()
                                      : "baud detected");
  // The log first: once the devices are open their bytes queue up, and a line read late is a
  // line stamped late.
  Status st = writer_.Open(options_.output_path, header, options_.fsync_interval_s);
  if (!st.ok()) return st;
  st = imu_.Open();
  if (st.ok()) st = gps_.Open();
  if (!st.ok()) {
    Abandon();
    return st;
  }
  status_.imu.connected = status_.gps.connected = true;
  return Status::Ok();
}

void Session::Abandon() {
  std::lock_guard<std::mutex> lock(mu_);
  writer_.Close();
  std::remove(options_.output_path.c_str());
}

void Session::SleepUnlessQuit(double seconds) {
  const double end = NowS() + seconds;
  while (!quit_ && NowS() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(
        static_cast<int>(std::clamp((end - NowS()) * 1000.0, 1.0, 20.0))));
}

void Session::Judge(Stream stream, const std::string& text, StreamStatus* st) {
  SentenceResult r = ParseSentence(text);
  if (r) {
    ++st->sentences;
    if (stream == Stream::kGps) {
      if (const auto* gga = std::get_if<GgaSentence>(&*r.sentence)) {
        status_.fix_quality = gga->fix_quality;
        status_.satellites = gga->satellites;
        status_.hdop = gga->hdop;
      }
    }
    return;
  }
  if (CheckSentenceChecksum(text) == ChecksumState::kBad)
    ++st->checksum_failures;
  else
    ++st->unreadable;
}

void Session::Write(Stream stream, std::vector<ReceivedLine>* lines) {
  if (lines->empty()) return;
  std::lock_guard<std::mutex> lock(mu_);
  StreamStatus& st = Of(stream);
  for (ReceivedLine& line : *lines) {
    // One clock, written in arrival order: a line stamped while the other thread held the lock
    // cannot go before what that thread wrote.
    const int64_t t_ns = std::max(line.t_ns, last_t_ns_);
    last_t_ns_ = t_ns;
    if (status_.write_error.empty()) {
      Status ws = writer_.Append(t_ns, stream, line.text);
      if (!ws.ok()) {
        status_.write_error = ws.message();
        quit_ = true;
      }
    }
    ++st.lines;
    Judge(stream, line.text, &st);
  }
  lines->clear();
}

void Session::Note(const std::string& comment) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!status_.write_error.empty()) return;
  Status ws = writer_.Comment(comment);
  if (!ws.ok()) {
    status_.write_error = ws.message();
    quit_ = true;
  }
}

void Session::Lost(Stream stream, const std::string& error) {
  const int64_t now = RealtimeNowNs();
  {
    std::lock_guard<std::mutex> lock(mu_);
    StreamStatus& st = Of(stream);
    st.connected = false;
    ++st.disconnects;
    st.lost_since_s = now * 1e-9;
    st.last_error = error;
  }
  Note(std::string(StreamName(stream)) + " lost at " + FormatTimeNs(now) + ": " + error);
}

void Session::Found(Stream stream) {
  const int64_t now = RealtimeNowNs();
  double start_s = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    StreamStatus& st = Of(stream);
    start_s = st.lost_since_s;
    st.gaps.push_back(TimeGap{start_s, now * 1e-9 - start_s});
    st.connected = true;
    st.lost_since_s = 0;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "gap %s from %s to %s (%.3f s): reopened %s", StreamName(stream),
                FormatTimeNs(static_cast<int64_t>(start_s * 1e9)).c_str(),
                FormatTimeNs(now).c_str(), now * 1e-9 - start_s,
                (stream == Stream::kImu ? options_.imu_device : options_.gps_device).c_str());
  Note(buf);
}

void Session::StreamLoop(Stream stream, Device* device, bool prepared) {
  double backoff_s = options_.reopen_first_backoff_s;
  bool prepare_failure_noted = false;
  std::vector<ReceivedLine> lines;
  while (!quit_) {
    if (!device->is_open()) {
      SleepUnlessQuit(backoff_s);
      if (quit_) break;
      Status st = device->Reopen();
      if (!st.ok()) {
        backoff_s = std::min(2 * backoff_s, options_.reopen_max_backoff_s);
        std::lock_guard<std::mutex> lock(mu_);
        Of(stream).last_error = st.message();
        continue;
      }
      Found(stream);
      backoff_s = options_.reopen_first_backoff_s;
      prepared = false;
    }
    if (!prepared) {
      Status st = device->Prepare(&lines);
      Write(stream, &lines);
      if (stream == Stream::kImu && first_prepare_ == 0) {
        // A configuration the sensor refuses at the start ends the recording before it began.
        if (!st.ok()) {
          std::lock_guard<std::mutex> lock(mu_);
          first_prepare_error_ = st.message();
        }
        first_prepare_ = st.ok() ? 1 : 2;
        if (!st.ok()) break;
      }
      if (st.ok()) {
        prepared = true;
        prepare_failure_noted = false;
      } else if (device->is_open()) {
        // Keep recording what comes; a GPS baud search is tried again, a failed VN-100
        // configuration is reported once (the sensor keeps its own settings).
        prepared = stream == Stream::kImu;
        {
          std::lock_guard<std::mutex> lock(mu_);
          Of(stream).last_error = st.message();
        }
        if (!prepare_failure_noted) Note(st.message());
        prepare_failure_noted = true;
        continue;
      } else {
        Lost(stream, st.message());
        continue;
      }
    }
    std::string error;
    ReadOutcome r = device->Read(options_.poll_interval_s, &lines, &error);
    Write(stream, &lines);
    if (r == ReadOutcome::kClosed) {
      device->Close();
      Lost(stream, error);
      backoff_s = options_.reopen_first_backoff_s;
    }
  }
  // What the kernel already holds arrived before the stop: it belongs in the log.
  for (int i = 0; i < 100 && device->is_open() && status_ok(); ++i) {
    std::string error;
    if (device->Read(0, &lines, &error) != ReadOutcome::kData) break;
    Write(stream, &lines);
  }
  device->Close();
}

RecorderStatus Session::Snapshot(double dt_s) {
  std::lock_guard<std::mutex> lock(mu_);
  const double now = NowS();
  for (Stream s : {Stream::kImu, Stream::kGps}) {
    StreamStatus& st = Of(s);
    size_t& at_tick = s == Stream::kImu ? imu_lines_at_tick_ : gps_lines_at_tick_;
    if (dt_s > 0) {
      st.rate_hz = (st.lines - at_tick) / dt_s;
      at_tick = st.lines;
    }
    double total = 0;
    for (const TimeGap& g : st.gaps) total += g.length_s;
    if (!st.connected && st.lost_since_s > 0) total += now - st.lost_since_s;
    st.gap_total_s = total;
  }
  status_.gps_baud = gps_.baud();
  return status_;
}

Status Session::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  Status st = writer_.Close();
  if (!status_.write_error.empty()) return Status::Error(status_.write_error);
  return st;
}

}  // namespace

std::string FormatStatusLine(const RecorderStatus& s) {
  char buf[1024];
  auto stream_part = [](const StreamStatus& st, char* out, size_t n) {
    if (st.connected)
      std::snprintf(out, n, "%6.1f Hz %7zu", st.rate_hz, st.lines);
    else
      std::snprintf(out, n, "LOST (%s) %7zu", st.last_error.c_str(), st.lines);
  };
  char imu[256], gps[256];
  stream_part(s.imu, imu, sizeof imu);
  stream_part(s.gps, gps, sizeof gps);
  char fix[64] = "no GGA yet";
  if (s.fix_quality >= 0)
    std::snprintf(fix, sizeof fix, "fix %d sats %d hdop %.1f", s.fix_quality, s.satellites, s.hdop);
  std::snprintf(buf, sizeof buf,
                "%6.0f s | imu %s | gps %s %s | checksum fail %zu/%zu | unreadable %zu/%zu | "
                "gaps %zu (%.1f s)/%zu (%.1f s)",
                s.elapsed_s, imu, gps, fix, s.imu.checksum_failures, s.gps.checksum_failures,
                s.imu.unreadable, s.gps.unreadable, s.imu.disconnects, s.imu.gap_total_s,
                s.gps.disconnects, s.gps.gap_total_s);
  return buf;
}

Status Record(const RecorderOptions& options, const std::atomic<bool>& stop,
              const std::function<void(const RecorderStatus&)>& on_status,
              RecorderStatus* final_status) {
  Session session(options);
  Status st = session.Start();
  if (!st.ok()) return st;
  const double start_s = NowS();
  std::thread imu_thread([&] {
    session.StreamLoop(Stream::kImu, &session.imu(), /*prepared=*/!options.configure_imu);
  });
  std::thread gps_thread(
      [&] { session.StreamLoop(Stream::kGps, &session.gps(), /*prepared=*/false); });
  double last_tick_s = start_s;
  while (!session.quit()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (session.first_prepare() == 2) {
      session.Stop();
      imu_thread.join();
      gps_thread.join();
      session.Abandon();
      return Status::Error(session.first_prepare_error());
    }
    const double now = NowS();
    if (stop.load() || (options.duration_s > 0 && now - start_s >= options.duration_s))
      session.Stop();
    if (now - last_tick_s >= options.status_interval_s) {
      RecorderStatus s = session.Snapshot(now - last_tick_s);
      s.elapsed_s = now - start_s;
      last_tick_s = now;
      if (on_status) on_status(s);
    }
  }
  imu_thread.join();
  gps_thread.join();
  st = session.Finish();
  if (final_status) {
    const double now = NowS();
    *final_status = session.Snapshot(0);
    final_status->elapsed_s = now - start_s;
    // At the end, the mean over the whole recording says more than the last interval.
    for (StreamStatus* st : {&final_status->imu, &final_status->gps})
      st->rate_hz = final_status->elapsed_s > 0 ? st->lines / final_status->elapsed_s : 0;
  }
  return st;
}

}  // namespace navfuse
