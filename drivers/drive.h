// Drive: one recording in memory. Both sample streams time-ordered, the raw lines they came
// from (for the drive log), and every line that was rejected, with where and why.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

enum class Stream { kImu, kGps };
const char* StreamName(Stream s);  // "imu", "gps"

// One received sentence, exactly as received (no CR/LF), with its receive time.
struct LogLine {
  int64_t t_ns = 0;  // receive time, Unix nanoseconds
  Stream stream = Stream::kImu;
  std::string text;
};

struct RejectedLine {
  std::string source;  // file (and, for bags, topic)
  int64_t line = 0;    // 1-based line, row or message number; 0 where there is none
  std::string reason;
  std::string text;     // the offending text, cut to 120 characters
  bool in_log = false;  // the line itself is kept in Drive::lines (else a "# rejected" comment)
};

struct TimeGap {
  double start_s = 0;  // time of the last sample before the gap
  double length_s = 0;
};

struct StreamStats {
  size_t count = 0;
  double first_s = kNaN, last_s = kNaN;
  double duration_s = 0;
  double mean_rate_hz = 0;    // (count - 1) / duration
  double median_dt_s = kNaN;  // median sample interval
  // Intervals longer than gap_threshold_s and than 1.5 median intervals.
  std::vector<TimeGap> gaps;
};

// A new field goes into DriveWithoutLines (below) too.
struct Drive {
  std::vector<ImuSample> imu;  // time-ordered
  std::vector<GpsFix> gps;     // time-ordered, fixes only (no-fix GGA counted below)
  std::vector<LogLine> lines;  // what the drive log holds
  std::vector<RejectedLine> rejects;
  std::vector<std::string> sources;  // the files read
  // Where the data first came from: the "# source: ..." lines a drive log header carries on.
  std::vector<std::string> origin;
  // Other comment lines of a drive log (gaps reported by `record`), each with the index of the
  // line it preceded, so that an import writes them back where they were.
  std::vector<std::pair<size_t, std::string>> comments;
  std::vector<std::string> notes;  // what the readers found worth saying (units, re-encoding)
  std::string mag_units_found;     // "gauss", "tesla (converted to gauss)", ...
  bool reencoded = false;          // some lines were written from numbers, not received text
  size_t no_fix_count = 0;         // GGA with fix quality 0 / RMC status V
  size_t ignored_sentences = 0;    // valid sentences of types we do not use (GSV, GSA, ...)
  size_t duplicates_dropped = 0;   // repeated GPS rows (same time, same fix) removed
  size_t time_backwards = 0;       // samples whose receive time went backwards in the input
};

// The part of a drive received in [t0_s, t1_s): its samples, fixes and log lines (the comments
// and rejects are left out; they point into the whole). For cutting a drive into pieces that
// are solved alone (bench/smoother_real --halves).
Drive DriveWindow(const Drive& d, double t0_s, double t1_s);

// d with every field but lines (the estimators' copy: an hour's lines are 150k strings).
Drive DriveWithoutLines(const Drive& d);

StreamStats ComputeStats(const std::vector<double>& times_s, double gap_threshold_s = 0.5);
StreamStats ImuStats(const Drive& d, double gap_threshold_s = 0.5);
StreamStats GpsStats(const Drive& d, double gap_threshold_s = 0.5);

}  // namespace navfuse
