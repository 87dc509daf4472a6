#include "drivers/nmea_gps_driver.h"

#include <cctype>
#include <cstdlib>

#include "drivers/sentences.h"

namespace navfuse {

ChecksumState CheckSentenceChecksum(std::string_view line) {
  size_t dollar = line.find('$');
  if (dollar == std::string_view::npos) return ChecksumState::kNoSentence;
  std::string_view rest = line.substr(dollar + 1);
  size_t star = rest.rfind('*');
  if (star == std::string_view::npos || star + 3 > rest.size()) return ChecksumState::kMissing;
  std::string_view cs = rest.substr(star + 1, 2);
  if (cs == "XX") return ChecksumState::kUnchecked;
  if (!std::isxdigit(static_cast<unsigned char>(cs[0])) ||
      !std::isxdigit(static_cast<unsigned char>(cs[1])))
    return ChecksumState::kBad;
  const long want = std::strtol(std::string(cs).c_str(), nullptr, 16);
  return want == NmeaChecksum(rest.substr(0, star)) ? ChecksumState::kGood : ChecksumState::kBad;
}

Status NmeaGpsDriver::OpenAt(int baud) {
  SerialOptions so;
  so.baud = baud;
  so.max_line_bytes = options_.max_line_bytes;
  reader_ = LineReader(&port_, options_.max_line_bytes);
  Status st = port_.Open(path_, so);
  if (!st.ok()) return Status::Error("GPS: " + st.message());
  return st;
}

Status NmeaGpsDriver::Open(const std::string& path, const NmeaGpsOptions& options) {
  path_ = path;
  options_ = options;
  return OpenAt(options.baud > 0 ? options.baud : 4800);
}

Status NmeaGpsDriver::Reopen() { return OpenAt(port_.baud()); }

Status NmeaGpsDriver::Detect(std::vector<ReceivedLine>* received) {
  if (options_.baud > 0) return Status::Ok();
  if (!port_.is_open()) return Status::Error("GPS on " + path_ + " is not open");
  const int first = port_.baud();
  std::string tried;
  for (int baud : {first, first == 4800 ? 9600 : 4800}) {
    if (baud != port_.baud()) {
      Status st = port_.SetBaud(baud);
      if (!st.ok()) return st;
      port_.DiscardInput();  // bytes from the wrong baud
      reader_.Reset();
    }
    std::vector<ReceivedLine> pending;
    const int64_t deadline =
        RealtimeNowNs() + static_cast<int64_t>(options_.detect_timeout_s * 1e9);
    while (RealtimeNowNs() < deadline) {
      std::string error;
      std::vector<ReceivedLine> lines;
      ReadOutcome r = reader_.ReadLines(0.1, &lines, &error);
      if (r == ReadOutcome::kClosed) {
        port_.Close();
        return Status::Error("GPS on " + path_ + ": " + error);
      }
      bool found = false;
      for (auto& l : lines) {
        found = found || CheckSentenceChecksum(l.text) == ChecksumState::kGood;
        pending.push_back(std::move(l));
      }
      if (found) {
        // Everything since the start of this baud's try was received at the right baud.
        for (auto& p : pending) received->push_back(std::move(p));
        return Status::Ok();
      }
    }
    detect_dropped_ += pending.size();
    tried += (tried.empty() ? "" : ", ") + std::to_string(baud);
  }
  return Status::Error("GPS on " + path_ + ": no NMEA sentence with a good checksum at " + tried +
                       " baud");
}

}  // namespace navfuse
