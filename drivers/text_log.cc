// Raw NMEA / VN-100 text logs: one sentence per line, as a terminal program or `cat` of the
// serial port saves them, optionally preceded by a receive time ("1711303183.227 $GPGGA,...",
// "[1711303183227] ...", "2024-03-24 17:56:31.123 $GPGGA,..."). Without receive times, GPS
// lines take their fix time (date from RMC, --date, or none) and VN-100 lines are spaced at the
// assumed output rate from the first fix.
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>

#include "drivers/readers.h"
#include "drivers/sentences.h"
#include "drivers/text_file.h"

namespace navfuse {
namespace {

struct Stamped {
  int64_t t_ns = 0;
  bool has_time = false;
  std::string_view sentence;
};

int64_t SecondsToNs(double s) { return std::llround(s * 1e9); }

// Whether int64 nanoseconds can hold the time (they end in 2262); a later one is no timestamp.
bool FitsNs(double s) { return std::fabs(s) < 9.2e9; }

double DaysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097.0 + static_cast<double>(doe) - 719468.0;
}

// "YYYY-MM-DD" -> Unix seconds of midnight UTC, or nullopt.
std::optional<double> ParseDate(std::string_view s) {
  int y, m, d;
  if (s.size() < 10 ||
      std::sscanf(std::string(s.substr(0, 10)).c_str(), "%4d-%2d-%2d", &y, &m, &d) != 3)
    return std::nullopt;
  if (m < 1 || m > 12 || d < 1 || d > 31) return std::nullopt;
  return DaysFromCivil(y, m, d) * 86400.0;
}

// Splits a line into an optional leading receive time and the sentence starting at '$'.
Stamped SplitLine(std::string_view line) {
  Stamped st;
  size_t dollar = line.find('$');
  if (dollar == std::string_view::npos) return st;
  st.sentence = line.substr(dollar);
  std::string_view prefix = line.substr(0, dollar);
  // Drop separators and a stream word left of the sentence ("<t> imu $VNYMR").
  while (!prefix.empty() &&
         (prefix.back() == ' ' || prefix.back() == ',' || prefix.back() == '\t' ||
          prefix.back() == ']' || prefix.back() == ':' || prefix.back() == ';' ||
          prefix.back() == '\'' || prefix.back() == '"' || prefix.back() == 'b')) {
    prefix.remove_suffix(1);
  }
  for (std::string_view word : {"imu", "gps", "IMU", "GPS"}) {
    if (prefix.size() >= word.size() && prefix.substr(prefix.size() - word.size()) == word) {
      prefix.remove_suffix(word.size());
      while (!prefix.empty() &&
             (prefix.back() == ' ' || prefix.back() == ',' || prefix.back() == '\t'))
        prefix.remove_suffix(1);
    }
  }
  while (!prefix.empty() && (prefix.front() == '[' || prefix.front() == ' '))
    prefix.remove_prefix(1);
  if (prefix.empty()) return st;
  // ISO date and time.
  if (auto day = ParseDate(prefix)) {
    int hh, mm;
    double ss;
    std::string rest(prefix.substr(10));
    if (!rest.empty() && (rest[0] == 'T' || rest[0] == ' ') &&
        std::sscanf(rest.c_str() + 1, "%2d:%2d:%lf", &hh, &mm, &ss) == 3 &&
        FitsNs(*day + hh * 3600.0 + mm * 60.0 + ss)) {
      st.t_ns = SecondsToNs(*day + hh * 3600.0 + mm * 60.0 + ss);
      st.has_time = true;
    }
    return st;
  }
  // A plain number: seconds, milliseconds, microseconds or nanoseconds by magnitude.
  std::string num(prefix);
  char* end = nullptr;
  double v = std::strtod(num.c_str(), &end);
  if (end != num.c_str() + num.size() || !(v > 0)) return st;
  double s = v > 1e17 ? v * 1e-9 : v > 1e14 ? v * 1e-6 : v > 1e11 ? v * 1e-3 : v;
  if (!FitsNs(s)) return st;
  st.t_ns = SecondsToNs(s);
  if (v > 1e17) {
    // Integer nanoseconds: exact, where a double would round them to 256 ns.
    char* int_end = nullptr;
    long long ns = std::strtoll(num.c_str(), &int_end, 10);
    if (int_end == num.c_str() + num.size()) st.t_ns = ns;
  }
  st.has_time = true;
  return st;
}

}  // namespace

Status ReadTextLog(const std::string& path, const ReadOptions& options, DriveBuilder* out) {
  std::string data;
  if (!ReadWholeFile(path, &data))
    return Status::Error(path + ": cannot open: " + std::strerror(errno));
  const std::vector<std::string_view> lines = SplitLines(data);
  out->AddSource(path);

  // Pass 1: do the lines carry receive times? Majority vote over lines with a sentence.
  size_t with_time = 0, with_sentence = 0;
  for (const auto& l : lines) {
    Stamped st = SplitLine(l);
    if (st.sentence.empty()) continue;
    ++with_sentence;
    with_time += st.has_time;
  }
  bool timed = with_sentence > 0 && with_time * 2 > with_sentence;

  std::optional<double> date_s;
  if (!options.date.empty()) {
    date_s = ParseDate(options.date);
    if (!date_s) return Status::Error("--date must be YYYY-MM-DD, got '" + options.date + "'");
  }
  if (!timed) {
    // The date, if no --date: from the first valid RMC.
    if (!date_s) {
      for (const auto& l : lines) {
        SentenceResult r = ParseSentence(l);
        if (!r) continue;
        if (auto* m = std::get_if<RmcSentence>(&*r.sentence); m && m->year > 0) {
          date_s = DaysFromCivil(m->year, m->month, m->day) * 86400.0;
          break;
        }
      }
    }
    out->Note(path + ": no receive times in the file; GPS lines timed by their fix time" +
              std::string(date_s ? ""
                                 : " (no date known: times are UTC seconds of day; give "
                                   "--date YYYY-MM-DD)") +
              ", VN-100 lines spaced at " + std::to_string(options.text_imu_rate_hz) + " Hz");
  }

  double day_offset_s = 0, last_tod = -1;
  double imu_base_s = kNaN;  // time of the last fix, to which following IMU lines are spaced
  int64_t imu_since_fix = 0;
  int64_t last_t_ns = 0;
  SourceRef where{path, 0};
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string_view l = lines[i];
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    where.line = static_cast<int64_t>(i + 1);
    if (l.find_first_not_of(" \t") == std::string_view::npos) continue;
    Stamped st = SplitLine(l);
    if (st.sentence.empty()) {
      out->Reject(where, "no '$' sentence on the line", l);
      continue;
    }
    int64_t t_ns = st.t_ns;
    if (!timed || !st.has_time) {
      // Time from the sentence itself.
      SentenceResult r = ParseSentence(st.sentence);
      double tod = kNaN;
      if (r) {
        if (auto* g = std::get_if<GgaSentence>(&*r.sentence)) tod = g->time_of_day_s;
        if (auto* m = std::get_if<RmcSentence>(&*r.sentence)) tod = m->time_of_day_s;
      }
      if (std::isfinite(tod)) {
        if (last_tod >= 0 && tod < last_tod - 43200) day_offset_s += 86400;  // past midnight
        last_tod = tod;
        double t = (date_s ? *date_s : 0.0) + day_offset_s + tod;
        if (timed) t = last_t_ns * 1e-9;  // a stray untimed line in a timed file
        t_ns = SecondsToNs(t);
        imu_base_s = t;
        imu_since_fix = 0;
      } else if (timed) {
        t_ns = last_t_ns;
      } else {
        double base = std::isfinite(imu_base_s) ? imu_base_s : (date_s ? *date_s : 0.0);
        t_ns = SecondsToNs(base + imu_since_fix / options.text_imu_rate_hz);
        ++imu_since_fix;
      }
    }
    last_t_ns = t_ns;
    out->AddSentence(t_ns, st.sentence, where);
  }
  return Status::Ok();
}

}  // namespace navfuse
