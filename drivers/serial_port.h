// A serial port as the devices need it: termios raw 8N1 at a chosen baud, reads with a timeout
// (poll), reopen after the device went away, and line assembly that stamps each line with the
// host clock (CLOCK_REALTIME) at the moment its last byte was read.
//
// Works the same on USB serial adapters (/dev/ttyUSB*, /dev/ttyACM*) and on pseudo-terminals
// (what `navfuse replay` offers), where the baud is accepted and ignored by the kernel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/status.h"

namespace navfuse {

// Unix nanoseconds from CLOCK_REALTIME: the one clock both streams are stamped with.
int64_t RealtimeNowNs();

// True for the bauds we map to termios speeds (4800 ... 921600).
bool IsSupportedBaud(int baud);

struct SerialOptions {
  int baud = 115200;            // bits per second; see IsSupportedBaud
  bool configure_tty = true;    // raw 8N1 via termios; false for plain files and FIFOs (tests)
  size_t max_line_bytes = 512;  // a line longer than this is cut and emitted as is (garbage)
};

// What one Read() found.
enum class ReadOutcome {
  kData,     // bytes were read
  kTimeout,  // nothing within the timeout
  kClosed,   // the device hung up, went away or failed (USB unplugged, pty master closed)
};

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens `path` (a device, a symlink to one, or a pty) and configures it.
  Status Open(const std::string& path, const SerialOptions& options);
  // Closes and opens again with the same path and options (the path may now name a new device).
  Status Reopen();
  void Close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  int baud() const { return options_.baud; }

  // Changes the baud of the open port (after the device was told to switch).
  Status SetBaud(int baud);
  // Drops whatever the kernel holds unread (after a baud change).
  void DiscardInput();

  // Writes all bytes (waits while the device is slow, up to timeout_s).
  Status Write(std::string_view bytes, double timeout_s = 1.0);

  // Waits up to timeout_s for bytes; appends them to *out. *error says why on kClosed.
  ReadOutcome Read(double timeout_s, std::string* out, std::string* error = nullptr);

 private:
  Status Configure();
  int fd_ = -1;
  std::string path_;
  SerialOptions options_;
};

// One line of text from a device, without its CR/LF, stamped when its last byte arrived.
struct ReceivedLine {
  int64_t t_ns = 0;
  std::string text;
};

// Splits a byte stream into lines. CR, LF and CRLF all end a line; empty lines are dropped;
// every other byte is kept as received (garbage included), so the log holds what came in.
class LineAssembler {
 public:
  explicit LineAssembler(size_t max_line_bytes = 512) : max_line_bytes_(max_line_bytes) {}
  // Feeds bytes that arrived at t_ns; completed lines are appended to *out with that stamp.
  void Feed(std::string_view bytes, int64_t t_ns, std::vector<ReceivedLine>* out);
  // The unfinished tail (e.g. when the device went away mid-line); cleared.
  std::string TakePartial();
  void Reset() { partial_.clear(); }
  size_t partial_size() const { return partial_.size(); }

 private:
  size_t max_line_bytes_;
  std::string partial_;
};

// Reads from a port into lines: the loop body every driver uses.
class LineReader {
 public:
  explicit LineReader(SerialPort* port, size_t max_line_bytes = 512)
      : port_(port), assembler_(max_line_bytes) {}
  // Waits up to timeout_s; completed lines (if any) are appended to *out.
  ReadOutcome ReadLines(double timeout_s, std::vector<ReceivedLine>* out,
                        std::string* error = nullptr);
  void Reset() { assembler_.Reset(); }
  LineAssembler& assembler() { return assembler_; }

 private:
  SerialPort* port_;
  LineAssembler assembler_;
  std::string buffer_;
};

}  // namespace navfuse
