// An NMEA 0183 GPS puck (BU-353 and alike) on a serial port: 4800 or 9600 baud, or found by
// trying both until a sentence with a good checksum arrives.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "drivers/serial_port.h"
#include "drivers/status.h"

namespace navfuse {

// What the "*CS" of the sentence in a line says.
enum class ChecksumState {
  kNoSentence,  // no '$' in the line
  kMissing,     // no '*' and two characters after it
  kUnchecked,   // "*XX", which the VN-100 allows
  kGood,
  kBad,
};
ChecksumState CheckSentenceChecksum(std::string_view line);

struct NmeaGpsOptions {
  int baud = 0;                   // 4800 or 9600 (any supported baud works); 0: try 4800, 9600
  double detect_timeout_s = 3.0;  // per baud tried, seconds (a puck talks at least once a second)
  size_t max_line_bytes = 512;    // longer lines are cut (noise at a wrong baud has no newlines)
};

class NmeaGpsDriver {
 public:
  NmeaGpsDriver() : reader_(&port_) {}

  // Opens the port at options.baud (4800 when detecting); Detect() then finds the baud.
  Status Open(const std::string& path, const NmeaGpsOptions& options);
  // With options.baud 0: tries the current baud, then the other one, on the open port, until a
  // sentence with a good checksum arrives. The lines read at the baud that worked go to
  // *received; lines read at a wrong baud are dropped (counted). No-op with a fixed baud.
  Status Detect(std::vector<ReceivedLine>* received);
  // Opens the same path again at the baud that worked last (then call Detect()).
  Status Reopen();
  bool detecting() const { return options_.baud == 0; }
  void Close() { port_.Close(); }

  ReadOutcome ReadLines(double timeout_s, std::vector<ReceivedLine>* out, std::string* error) {
    return reader_.ReadLines(timeout_s, out, error);
  }
  SerialPort& port() { return port_; }
  int baud() const { return port_.baud(); }
  // Lines dropped while detecting the baud.
  size_t detect_dropped_lines() const { return detect_dropped_; }

 private:
  Status OpenAt(int baud);
  SerialPort port_;
  LineReader reader_;
  std::string path_;
  NmeaGpsOptions options_;
  size_t detect_dropped_ = 0;
};

}  // namespace navfuse
