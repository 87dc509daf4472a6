#include "drivers/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

namespace navfuse {
namespace {

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

bool BaudToSpeed(int baud, speed_t* speed) {
  switch (baud) {
    case 4800:
      *speed = B4800;
      return true;
    case 9600:
      *speed = B9600;
      return true;
    case 19200:
      *speed = B19200;
      return true;
    case 38400:
      *speed = B38400;
      return true;
    case 57600:
      *speed = B57600;
      return true;
    case 115200:
      *speed = B115200;
      return true;
    case 230400:
      *speed = B230400;
      return true;
    case 460800:
      *speed = B460800;
      return true;
    case 921600:
      *speed = B921600;
      return true;
    default:
      return false;
  }
}

int TimeoutMs(double timeout_s) {
  if (!(timeout_s > 0)) return 0;
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}

}  // namespace

int64_t RealtimeNowNs() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool IsSupportedBaud(int baud) {
  speed_t s;
  return BaudToSpeed(baud, &s);
}

SerialPort::~SerialPort() { Close(); }

Status SerialPort::Open(const std::string& path, const SerialOptions& options) {
  Close();
  path_ = path;
  options_ = options;
  if (options_.configure_tty && !IsSupportedBaud(options_.baud))
    return Status::Error("serial port " + path + ": unsupported baud " +
                         std::to_string(options_.baud));
  // O_NONBLOCK so that opening a tty never waits for carrier; reads go through poll anyway.
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return Status::Error(Errno("cannot open", path));
  if (options_.configure_tty) {
    Status st = Configure();
    if (!st.ok()) {
      Close();
      return st;
    }
  }
  return Status::Ok();
}

Status SerialPort::Reopen() { return Open(path_, options_); }

void SerialPort::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status SerialPort::Configure() {
  termios tio;
  if (tcgetattr(fd_, &tio) != 0) return Status::Error(Errno("not a serial port:", path_));
  cfmakeraw(&tio);  // no echo, no line editing, no CR/LF translation, 8 bits
  tio.c_cflag &= ~(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;  // 8N1, ignore modem lines, receiver on
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  speed_t speed = B0;
  if (!BaudToSpeed(options_.baud, &speed))
    return Status::Error("serial port " + path_ + ": unsupported baud " +
                         std::to_string(options_.baud));
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd_, TCSANOW, &tio) != 0) return Status::Error(Errno("cannot configure", path_));
  return Status::Ok();
}

Status SerialPort::SetBaud(int baud) {
  if (!IsSupportedBaud(baud))
    return Status::Error("serial port " + path_ + ": unsupported baud " + std::to_string(baud));
  options_.baud = baud;
  if (fd_ < 0 || !options_.configure_tty) return Status::Ok();
  // Let what we wrote at the old baud leave first: the device answers before it switches.
  tcdrain(fd_);
  return Configure();
}

void SerialPort::DiscardInput() {
  if (fd_ >= 0 && options_.configure_tty) tcflush(fd_, TCIFLUSH);
}

Status SerialPort::Write(std::string_view bytes, double timeout_s) {
  if (fd_ < 0) return Status::Error("serial port " + path_ + " is not open");
  const int64_t deadline = RealtimeNowNs() + static_cast<int64_t>(timeout_s * 1e9);
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
      return Status::Error(Errno("cannot write to", path_));
    const int64_t left_ns = deadline - RealtimeNowNs();
    if (left_ns <= 0) return Status::Error("serial port " + path_ + ": write timed out");
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left_ns / 1000000 + 1));
  }
  return Status::Ok();
}

ReadOutcome SerialPort::Read(double timeout_s, std::string* out, std::string* error) {
  if (fd_ < 0) {
    if (error) *error = "serial port " + path_ + " is not open";
    return ReadOutcome::kClosed;
  }
  pollfd p{fd_, POLLIN, 0};
  int r = ::poll(&p, 1, TimeoutMs(timeout_s));
  if (r < 0) {
    if (errno == EINTR) return ReadOutcome::kTimeout;
    if (error) *error = Errno("poll failed on", path_);
    return ReadOutcome::kClosed;
  }
  if (r == 0) return ReadOutcome::kTimeout;
  char buf[4096];
  ssize_t n = ::read(fd_, buf, sizeof buf);
  if (n > 0) {
    out->append(buf, static_cast<size_t>(n));
    return ReadOutcome::kData;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
    // Readable but nothing there: a hangup shows as POLLHUP with nothing to read.
    if (!(p.revents & (POLLHUP | POLLERR | POLLNVAL))) return ReadOutcome::kTimeout;
  }
  if (error) {
    if (n == 0)
      *error = "device " + path_ + " hung up";
    else if (n < 0)
      *error = Errno("read error on", path_);
    else
      *error = "device " + path_ + " hung up";
  }
  // A plain file at its end reads 0 too; with configure_tty off (tests on files) that is the end.
  return ReadOutcome::kClosed;
}

void LineAssembler::Feed(std::string_view bytes, int64_t t_ns, std::vector<ReceivedLine>* out) {
  for (char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (!partial_.empty()) out->push_back(ReceivedLine{t_ns, std::move(partial_)});
      partial_.clear();
      continue;
    }
    partial_.push_back(c);
    if (partial_.size() >= max_line_bytes_) {
      out->push_back(ReceivedLine{t_ns, std::move(partial_)});
      partial_.clear();
    }
  }
}

std::string LineAssembler::TakePartial() {
  std::string s = std::move(partial_);
  partial_.clear();
  return s;
}

ReadOutcome LineReader::ReadLines(double timeout_s, std::vector<ReceivedLine>* out,
                                  std::string* error) {
  buffer_.clear();
  ReadOutcome r = port_->Read(timeout_s, &buffer_, error);
  if (r == ReadOutcome::kData) assembler_.Feed(buffer_, RealtimeNowNs(), out);
  return r;
}

}  // namespace navfuse
