#include "drivers/drive_log.h"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <fstream>

#include "drivers/drive_builder.h"
#include "drivers/readers.h"
#include "drivers/text_file.h"

namespace navfuse {
namespace {

double MonotonicS() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Tabs separate the fields of a "# rejected" comment; none may appear inside them.
std::string NoTabs(std::string s) {
  for (char& c : s) {
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

constexpr std::string_view kRejectedPrefix = "# rejected\t";
constexpr std::string_view kSourcePrefix = "# source: ";
constexpr std::string_view kReencodedLine =
    "# re-encoded: some lines were written from numbers; the recording kept no sentences";

// FormatTimeNs appended to *out: "<seconds>.<9 digits>", '-' first when negative.
void AppendTimeNs(int64_t t_ns, std::string* out) {
  bool neg = t_ns < 0;
  uint64_t a = neg ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  constexpr uint64_t kNsPerS = 1000000000;
  char b[32];
  char* p = b;
  if (neg) *p++ = '-';
  p = std::to_chars(p, b + sizeof b, a / kNsPerS).ptr;
  *p++ = '.';
  uint64_t frac = a % kNsPerS;
  for (int i = 8; i >= 0; --i, frac /= 10) p[i] = static_cast<char>('0' + frac % 10);
  out->append(b, static_cast<size_t>(p + 9 - b));
}

// A '#' line of a drive log: the header's origin and re-encoding, a sourceless reject, or a
// comment of `record` kept for the import.
void ReadComment(std::string_view l, DriveBuilder* out, bool* saw_origin) {
  if (l.rfind(kSourcePrefix, 0) == 0) {
    out->AddOrigin(std::string(l.substr(kSourcePrefix.size())));
    *saw_origin = true;
  } else if (l == kReencodedLine) {
    out->SetReencoded();
  } else if (l.rfind(kRejectedPrefix, 0) == 0) {
    RejectedLine r;
    std::string_view rest = l.substr(kRejectedPrefix.size());
    std::string_view parts[4];
    for (int k = 0; k < 4; ++k) {
      size_t tab = k < 3 ? rest.find('\t') : std::string_view::npos;
      parts[k] = rest.substr(0, tab);
      rest = tab == std::string_view::npos ? std::string_view() : rest.substr(tab + 1);
    }
    r.source = std::string(parts[0]);
    r.line = std::strtoll(std::string(parts[1]).c_str(), nullptr, 10);
    r.reason = std::string(parts[2]);
    r.text = std::string(parts[3]);
    out->RestoreReject(std::move(r));
  } else {
    out->AddLogComment(std::string(l.substr(l.size() > 1 && l[1] == ' ' ? 2 : 1)));
  }
}

}  // namespace

std::string FormatTimeNs(int64_t t_ns) {
  std::string s;
  AppendTimeNs(t_ns, &s);
  return s;
}

bool ParseTimeNs(std::string_view text, int64_t* t_ns) {
  if (text.empty() || text.size() > 30) return false;
  bool neg = false;
  size_t i = 0;
  if (text[0] == '-') {
    neg = true;
    i = 1;
  }
  int64_t sec = 0;
  size_t digits = 0;
  for (; i < text.size() && text[i] != '.'; ++i, ++digits) {
    if (text[i] < '0' || text[i] > '9' || digits >= 12) return false;
    sec = sec * 10 + (text[i] - '0');
  }
  if (digits == 0) return false;
  int64_t frac = 0;
  int frac_digits = 0;
  if (i < text.size()) {
    ++i;  // '.'
    for (; i < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9') return false;
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      }
    }
  }
  for (; frac_digits < 9; ++frac_digits) frac *= 10;
  // Twelve digits of seconds do not fit in int64 nanoseconds (the limit is year 2262).
  if (sec > (INT64_MAX - frac) / 1000000000LL) return false;
  int64_t v = sec * 1000000000LL + frac;
  *t_ns = neg ? -v : v;
  return true;
}

Status WriteDriveLog(const Drive& drive, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  // Written in blocks: one buffer the size of the log would be as large again as the drive.
  constexpr size_t kBlockBytes = 1 << 20;
  std::string out;
  out.reserve(kBlockBytes + 4096);
  bool ok = true;
  auto flush = [&](size_t at_least) {
    if (out.size() < at_least) return;
    ok = std::fwrite(out.data(), 1, out.size(), f) == out.size() && ok;
    out.clear();
  };
  out += kDriveLogMagic;
  out += '\n';
  for (const auto& o : drive.origin) {
    out += kSourcePrefix;
    out += o;
    out += '\n';
  }
  if (drive.reencoded) {
    out += kReencodedLine;
    out += '\n';
  }
  for (const auto& r : drive.rejects) {
    if (r.in_log) continue;
    out += kRejectedPrefix;
    out += NoTabs(r.source) + "\t" + std::to_string(r.line) + "\t" + NoTabs(r.reason) + "\t" +
           NoTabs(r.text) + "\n";
    flush(kBlockBytes);
  }
  size_t c = 0;
  for (size_t i = 0; i <= drive.lines.size(); ++i) {
    while (c < drive.comments.size() && drive.comments[c].first <= i) {
      out += "# " + drive.comments[c].second + "\n";
      ++c;
    }
    if (i == drive.lines.size()) break;
    const LogLine& l = drive.lines[i];
    AppendTimeNs(l.t_ns, &out);
    out += ' ';
    out += StreamName(l.stream);
    out += ' ';
    out += l.text;
    out += '\n';
    flush(kBlockBytes);
  }
  flush(0);
  ok = (std::fclose(f) == 0) && ok;
  return ok ? Status::Ok() : Status::Error(path + ": write failed: " + std::strerror(errno));
}

Status ReadDriveLog(const std::string& path, DriveBuilder* out) {
  FileLineReader in;
  if (!in.Open(path)) return Status::Error(path + ": cannot open: " + std::strerror(errno));
  out->AddSource(path);
  out->Reserve(in.EstimatedLines());
  std::string_view line;
  SourceRef where{path, 0};
  bool saw_origin = false;
  while (in.Next(&line)) {
    const int64_t n = ++where.line;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (n == 1) {
      if (line != kDriveLogMagic) return Status::Error(path + ":1: not a navfuse drive log");
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '#') {
      ReadComment(line, out, &saw_origin);
      continue;
    }
    size_t sp1 = line.find(' ');
    size_t sp2 = sp1 == std::string_view::npos ? std::string_view::npos : line.find(' ', sp1 + 1);
    int64_t t_ns;
    if (sp2 == std::string_view::npos || !ParseTimeNs(line.substr(0, sp1), &t_ns)) {
      out->Reject(where, "drive log line not '<time> <stream> <sentence>'", line);
      continue;
    }
    std::string_view stream = line.substr(sp1 + 1, sp2 - sp1 - 1);
    Stream s;
    if (stream == "imu") {
      s = Stream::kImu;
    } else if (stream == "gps") {
      s = Stream::kGps;
    } else {
      out->Reject(where, "unknown stream '" + std::string(stream) + "'", line);
      continue;
    }
    out->AddLogLine(t_ns, s, line.substr(sp2 + 1), where);
  }
  if (!saw_origin) out->AddOrigin(path);
  return Status::Ok();
}

DriveLogWriter::~DriveLogWriter() { Close(); }

Status DriveLogWriter::Open(const std::string& path, std::string_view header_comment,
                            double fsync_interval_s) {
  Close();
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  path_ = path;
  fsync_interval_s_ = fsync_interval_s;
  last_sync_s_ = MonotonicS();
  std::fprintf(file_, "%.*s\n", static_cast<int>(kDriveLogMagic.size()), kDriveLogMagic.data());
  if (!header_comment.empty()) {
    std::fprintf(file_, "%.*s%.*s\n", static_cast<int>(kSourcePrefix.size()), kSourcePrefix.data(),
                 static_cast<int>(header_comment.size()), header_comment.data());
  }
  if (std::fflush(file_) != 0) return Status::Error(path_ + ": write failed");
  return Sync();
}

Status DriveLogWriter::Append(int64_t t_ns, Stream stream, std::string_view text) {
  if (!file_) return Status::Error("drive log not open");
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  std::string line = FormatTimeNs(t_ns) + " " + StreamName(stream) + " ";
  line.append(text.data(), text.size());
  // A line with a NUL or line break inside would break the format: make them visible instead.
  for (size_t i = line.size() - text.size(); i < line.size(); ++i) {
    if (line[i] == '\0' || line[i] == '\n' || line[i] == '\r') line[i] = '?';
  }
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    return Status::Error(path_ + ": write failed: " + std::strerror(errno));
  if (MonotonicS() - last_sync_s_ >= fsync_interval_s_) return Sync();
  return Status::Ok();
}

Status DriveLogWriter::Comment(std::string_view text) {
  if (!file_) return Status::Error("drive log not open");
  std::fprintf(file_, "# %.*s\n", static_cast<int>(text.size()), text.data());
  if (std::fflush(file_) != 0) return Status::Error(path_ + ": write failed");
  return Status::Ok();
}

Status DriveLogWriter::Sync() {
  if (!file_) return Status::Ok();
  last_sync_s_ = MonotonicS();
  if (std::fflush(file_) != 0 || fsync(fileno(file_)) != 0)
    return Status::Error(path_ + ": fsync failed: " + std::strerror(errno));
  return Status::Ok();
}

Status DriveLogWriter::Close() {
  if (!file_) return Status::Ok();
  Status s = Sync();
  if (std::fclose(file_) != 0 && s.ok()) s = Status::Error(path_ + ": close failed");
  file_ = nullptr;
  return s;
}

}  // namespace navfuse
