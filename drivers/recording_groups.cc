#include "drivers/recording_groups.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>

#include "drivers/pending_read.h"

namespace fs = std::filesystem;

namespace navfuse {
namespace {

constexpr double kDay_s = 86400.0;

double Min(double a, double b) {
  return std::isfinite(a) ? (std::isfinite(b) ? std::min(a, b) : a) : b;
}
double Max(double a, double b) {
  return std::isfinite(a) ? (std::isfinite(b) ? std::max(a, b) : a) : b;
}

void Widen(StreamSpan* span, const StreamSpan& more) {
  span->count += more.count;
  span->first_s = Min(span->first_s, more.first_s);
  span->last_s = Max(span->last_s, more.last_s);
}

// A unit as notes name it: relative to the folder it was found in, else its file name.
std::string Name(const InputUnit& u) {
  if (u.from_folder) return fs::path(u.path).lexically_relative(u.argument).string();
  return fs::path(u.path).filename().string();
}

// Richer formats first: a bag keeps receive times and every field; a CSV export keeps fewer.
int FormatRank(Format f) {
  switch (f) {
    case Format::kRos1Bag:
    case Format::kRos2Sqlite:
    case Format::kMcap:
      return 5;
    case Format::kDriveLog:
      return 4;
    case Format::kMat:
      return 3;
    case Format::kTextLog:
      return 2;
    case Format::kCsv:
      return 1;
    case Format::kUnknown:
      break;
  }
  return 0;
}

std::string UtcText(double t_s, const char* format) {
  std::time_t t = static_cast<std::time_t>(std::floor(t_s));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, format, &tm);
  return b;
}

std::vector<double> ImuTimes(const Drive& d) {
  std::vector<double> t(d.imu.size());
  for (size_t i = 0; i < d.imu.size(); ++i) t[i] = d.imu[i].t_s;
  return t;
}
std::vector<double> GpsTimes(const Drive& d) {
  std::vector<double> t(d.gps.size());
  for (size_t i = 0; i < d.gps.size(); ++i) t[i] = d.gps[i].t_s;
  return t;
}

StreamSpan SpanOf(const std::vector<double>& t) {
  StreamSpan s;
  s.count = t.size();
  if (!t.empty()) s.first_s = t.front(), s.last_s = t.back();
  return s;
}

bool NearSome(const std::vector<double>& sorted, double t, double tol) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), t - tol);
  return it != sorted.end() && *it <= t + tol;
}

size_t CountIn(const std::vector<double>& sorted, double t0, double t1) {
  return static_cast<size_t>(std::upper_bound(sorted.begin(), sorted.end(), t1) -
                             std::lower_bound(sorted.begin(), sorted.end(), t0));
}

// a and b hold the same samples where they overlap, and one's span lies inside the other's (a
// bag trimmed from a longer CSV export, or the reverse): counts in the overlap agree, and so do
// five sampled times of each.
bool SameStream(const std::vector<double>& a, const std::vector<double>& b,
                const GroupingOptions& o) {
  if (a.empty() || b.empty()) return false;
  const double tol = o.duplicate_time_tolerance_s;
  const double t0 = std::max(a.front(), b.front()) - tol, t1 = std::min(a.back(), b.back()) + tol;
  const bool inside = (a.front() - tol <= b.front() && b.back() <= a.back() + tol) ||
                      (b.front() - tol <= a.front() && a.back() <= b.back() + tol);
  if (!inside || t1 <= t0) return false;
  const double na = static_cast<double>(CountIn(a, t0, t1));
  const double nb = static_cast<double>(CountIn(b, t0, t1));
  if (std::fabs(na - nb) > std::max(1.0, o.duplicate_count_tolerance * std::max(na, nb)))
    return false;
  for (const auto* pair : {&a, &b}) {
    const std::vector<double>& from = *pair;
    const std::vector<double>& in = pair == &a ? b : a;
    const size_t i0 = std::lower_bound(from.begin(), from.end(), t0) - from.begin();
    const size_t i1 = std::upper_bound(from.begin(), from.end(), t1) - from.begin();
    if (i1 <= i0) return false;
    for (size_t k = 0; k <= 4; ++k) {
      if (!NearSome(in, from[i0 + (i1 - 1 - i0) * k / 4], tol)) return false;
    }
  }
  return true;
}

// Every stream b holds, a holds too, with the same samples.
bool HoldsCopyOf(const RecordingPart& a, const RecordingPart& b, const GroupingOptions& o) {
  if (b.imu.count == 0 && b.gps.count == 0) return false;
  if (b.imu.count > 0 && !SameStream(ImuTimes(a.drive), ImuTimes(b.drive), o)) return false;
  if (b.gps.count > 0 && !SameStream(GpsTimes(a.drive), GpsTimes(b.drive), o)) return false;
  return true;
}

std::string StreamsText(const StreamSpan& imu, const StreamSpan& gps) {
  std::string s;
  if (imu.count) s += "imu " + std::to_string(imu.count);
  if (gps.count) s += std::string(s.empty() ? "" : ", ") + "gps " + std::to_string(gps.count);
  return s.empty() ? "no samples" : s;
}

void FillSpans(RecordingPart* p) {
  p->imu = SpanOf(ImuTimes(p->drive));
  p->gps = SpanOf(GpsTimes(p->drive));
}

// Reads part->unit into part->drive, keeping the unfinished read when keep_pending.
Status ReadUnitAlone(const ReadOptions& options, bool keep_pending, RecordingPart* part) {
  auto read = std::make_shared<PendingRead>();
  Status st = ReadInputUnit(part->unit, options, read.get());
  if (!st.ok()) return st;
  if (keep_pending) {
    part->drive = PendingRead(*read).Finish();
    part->pending = std::move(read);
  } else {
    part->drive = std::move(*read).Finish();
    part->pending.reset();
  }
  FillSpans(part);
  return Status::Ok();
}

// Reads one unit alone. Parts of a folder with no samples only leave their notes; a file named
// is kept as it is (the job then says what it lacks). keep_pending: the part may be joined.
Status ReadPart(const InputUnit& unit, const ReadOptions& options, bool keep_pending,
                RecordingGroups* groups, std::vector<RecordingPart>* parts) {
  if (!unit.skip_note.empty()) {
    groups->notes.push_back(unit.skip_note);
    return Status::Ok();
  }
  RecordingPart part;
  part.unit = unit;
  Status st = ReadUnitAlone(options, keep_pending, &part);
  if (!st.ok()) return st;
  if (part.imu.count == 0 && part.gps.count == 0 && unit.from_folder) {
    for (auto& n : part.drive.notes) groups->notes.push_back(n);
    return Status::Ok();
  }
  part.format = DetectFormat(unit.files.front());
  part.dateless = options.date.empty() && part.format == Format::kTextLog && part.imu.count == 0 &&
                  part.last_s() < 2 * kDay_s;
  parts->push_back(std::move(part));
  return Status::Ok();
}

// ", 2.6 s more than X" where the copy dropped covers more time than the one kept.
std::string SpanDifference(const RecordingPart& kept, const RecordingPart& dropped) {
  const double more = (dropped.last_s() - dropped.first_s()) - (kept.last_s() - kept.first_s());
  if (more < 0.5) return "";
  char b[64];
  std::snprintf(b, sizeof b, " where both have data; it covers %.1f s more", more);
  return b;
}

// Drops each part whose every stream a richer part holds too, with a note naming the kept copy.
void DropCopies(const GroupingOptions& o, std::vector<RecordingPart>* parts,
                std::vector<std::string>* notes) {
  auto richer = [](const RecordingPart& a, const RecordingPart& b) {
    const int sa = (a.imu.count > 0) + (a.gps.count > 0),
              sb = (b.imu.count > 0) + (b.gps.count > 0);
    if (sa != sb) return sa > sb;
    return FormatRank(a.format) > FormatRank(b.format);
  };
  std::stable_sort(parts->begin(), parts->end(), richer);
  std::vector<RecordingPart> kept;
  for (auto& p : *parts) {
    const RecordingPart* copy_of = nullptr;
    for (const auto& k : kept) {
      if (!p.dateless && !k.dateless && HoldsCopyOf(k, p, o)) {
        copy_of = &k;
        break;
      }
    }
    if (!copy_of) {
      kept.push_back(std::move(p));
      continue;
    }
    notes->push_back(Name(p.unit) + " holds the same data as " + Name(copy_of->unit) + " (" +
                     StreamsText(p.imu, p.gps) + ", same times" + SpanDifference(*copy_of, p) +
                     "): read once, from " + Name(copy_of->unit) + " (" +
                     FormatName(copy_of->format) +
                     (FormatRank(copy_of->format) > FormatRank(p.format)
                          ? std::string(", the richer format than ") + FormatName(p.format)
                          : std::string(", which holds more streams")) +
                     ")");
  }
  *parts = std::move(kept);
}

// The UTC day (Unix seconds of its midnight) on which the times of day of d overlap dated part a.
bool DayPlacing(const RecordingPart& d, const RecordingPart& a, double* day_s) {
  const double d0 = std::fmod(d.first_s(), kDay_s), len = d.last_s() - d.first_s();
  for (double day = std::floor(a.first_s() / kDay_s) - 1; day <= std::floor(a.last_s() / kDay_s);
       ++day) {
    const double t0 = day * kDay_s + d0, t1 = t0 + len;
    if (t0 <= a.last_s() && t1 >= a.first_s()) {
      *day_s = day * kDay_s;
      return true;
    }
  }
  return false;
}

// A dateless GPS text file: placed on the date of the dated recording its times of day overlap
// and read with it when that recording has no GPS of its own; not read when it has (its fixes
// would be a second, clockless copy); kept apart when it overlaps none.
Status PlaceDateless(const ReadOptions& options, std::vector<RecordingPart>* parts,
                     std::vector<std::string>* notes) {
  for (auto& d : *parts) {
    if (!d.dateless) continue;
    const RecordingPart* over = nullptr;
    double day_s = 0;
    bool has_gps = false;
    for (const auto& a : *parts) {
      double day = 0;
      if (a.dateless || !DayPlacing(d, a, &day)) continue;
      if (!over) over = &a, day_s = day;
      if (day == day_s) has_gps = has_gps || a.gps.count > 0;
    }
    const std::string name = Name(d.unit);
    if (!over) {
      notes->push_back(name + ": GPS with times of day only, in no dated recording's span: " +
                       "kept apart (give --date YYYY-MM-DD to place it)");
      continue;
    }
    const std::string date = UtcText(day_s, "%Y-%m-%d");
    if (has_gps) {
      notes->push_back(name + ": GPS with times of day only; on " + date + " they overlap " +
                       Name(over->unit) +
                       ", whose GPS has receive times: not read (a second copy without a clock)");
      d.unit.path.clear();  // dropped below
      continue;
    }
    ReadOptions placed = options;
    placed.date = date;
    Status st = ReadUnitAlone(placed, true, &d);
    if (!st.ok()) return st;
    d.dateless = false;
    d.placed_date = date;
    notes->push_back(name + ": GPS with times of day only, placed on " + date +
                     " (the UTC date of " + Name(over->unit) + ", whose span its times overlap)");
  }
  parts->erase(std::remove_if(parts->begin(), parts->end(),
                              [](const RecordingPart& p) { return p.unit.path.empty(); }),
               parts->end());
  return Status::Ok();
}

// Parts by start time; those that overlap or touch are one recording. Dateless parts stand alone.
std::vector<Recording> JoinByTime(const GroupingOptions& o, std::vector<RecordingPart> parts) {
  std::stable_sort(parts.begin(), parts.end(), [](const RecordingPart& a, const RecordingPart& b) {
    if (a.dateless != b.dateless) return b.dateless;
    return a.first_s() < b.first_s();
  });
  std::vector<Recording> out;
  for (auto& p : parts) {
    const bool join = !out.empty() && !p.dateless && !out.back().parts.back().dateless &&
                      p.first_s() <= out.back().last_s() + o.touch_gap_s;
    if (!join) out.emplace_back();
    Widen(&out.back().imu, p.imu);
    Widen(&out.back().gps, p.gps);
    out.back().parts.push_back(std::move(p));
  }
  for (auto& r : out) {  // the files of a recording in the order they were found
    std::stable_sort(
        r.parts.begin(), r.parts.end(),
        [](const RecordingPart& a, const RecordingPart& b) { return a.unit.path < b.unit.path; });
  }
  return out;
}

// The parts' unfinished reads appended in order and finished: what reading the parts' files
// one after the other gives. False when a read is missing or two parts hold the same file.
bool JoinPending(Recording* r, Drive* drive) {
  for (const auto& p : r->parts) {
    if (!p.pending) return false;
  }
  PendingRead joined = std::move(*r->parts.front().pending);
  r->parts.front().pending.reset();
  for (size_t i = 1; i < r->parts.size(); ++i) {
    if (!joined.Append(std::move(*r->parts[i].pending))) return false;
    r->parts[i].pending.reset();
  }
  *drive = std::move(joined).Finish();
  return true;
}

std::string Quote(const std::string& a) {
  return a.find_first_of(" \t\"'") == std::string::npos ? a : "'" + a + "'";
}

}  // namespace

double RecordingPart::first_s() const { return Min(imu.first_s, gps.first_s); }
double RecordingPart::last_s() const { return Max(imu.last_s, gps.last_s); }
double Recording::first_s() const { return Min(imu.first_s, gps.first_s); }
double Recording::last_s() const { return Max(imu.last_s, gps.last_s); }
std::vector<std::string> Recording::paths() const {
  std::vector<std::string> p;
  for (const auto& part : parts) p.push_back(part.unit.path);
  return p;
}

Status GroupRecordings(const std::vector<std::string>& paths, const ReadOptions& options,
                       const GroupingOptions& grouping, RecordingGroups* groups) {
  std::vector<InputUnit> units;
  Status st = CollectInputs(paths, &units);
  if (!st.ok()) return st;
  std::vector<RecordingPart> parts;
  std::map<std::string, size_t> parts_of_folder;
  for (const auto& unit : units) {
    groups->from_folder = groups->from_folder || unit.from_folder;
    const size_t before = parts.size();
    st = ReadPart(unit, options, units.size() > 1, groups, &parts);
    if (!st.ok()) return st;
    if (unit.from_folder) parts_of_folder[unit.argument] += parts.size() - before;
  }
  for (const auto& [folder, n] : parts_of_folder) {
    if (n == 0) {
      return Status::Error(folder + ": folder holds no recording navfuse can read" +
                           (groups->notes.empty() ? "" : " (" + groups->notes.front() + ")"));
    }
  }
  DropCopies(grouping, &parts, &groups->notes);
  st = PlaceDateless(options, &parts, &groups->notes);
  if (!st.ok()) return st;
  groups->recordings = JoinByTime(grouping, std::move(parts));
  for (auto& r : groups->recordings) {
    if (r.parts.size() == 1) r.parts.front().pending.reset();  // read alone, never joined
  }
  return Status::Ok();
}

Status ReadGroupedRecording(RecordingGroups* groups, size_t index, const ReadOptions& options,
                            Drive* drive, bool with_notes) {
  Recording& r = groups->recordings.at(index);
  if (r.parts.size() == 1) {
    *drive = std::move(r.parts.front().drive);
  } else if (!JoinPending(&r, drive)) {
    std::vector<InputUnit> units;
    std::vector<ReadOptions> per_unit;
    for (const auto& p : r.parts) {
      units.push_back(p.unit);
      per_unit.push_back(options);
      if (!p.placed_date.empty()) per_unit.back().date = p.placed_date;
    }
    *drive = Drive();
    Status st = ReadInputUnits(units, per_unit, drive);
    if (!st.ok()) return st;
  }
  if (with_notes)
    drive->notes.insert(drive->notes.end(), groups->notes.begin(), groups->notes.end());
  return Status::Ok();
}

nlohmann::json RecordingsJson(const RecordingGroups& groups) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : groups.recordings) {
    const bool dateless = r.parts.front().dateless;
    out.push_back(
        {{"files", r.paths()},
         {"imu_count", r.imu.count},
         {"gps_count", r.gps.count},
         {"start_s", r.first_s()},
         {"start_utc", UtcText(r.first_s(), dateless ? "%H:%M:%S" : "%Y-%m-%dT%H:%M:%SZ")},
         {"duration_s", r.last_s() - r.first_s()},
         {"times_of_day_only", dateless}});
  }
  return out;
}

std::vector<std::string> RecordingLines(const RecordingGroups& groups) {
  std::vector<std::string> lines;
  for (size_t i = 0; i < groups.recordings.size(); ++i) {
    const Recording& r = groups.recordings[i];
    std::string files;
    for (const auto& p : r.paths()) files += (files.empty() ? "" : ", ") + p;
    const bool dateless = r.parts.front().dateless;
    char dur[32];
    std::snprintf(dur, sizeof dur, "%.0f s", r.last_s() - r.first_s());
    lines.push_back(std::to_string(i + 1) + ". " + files + ": " + StreamsText(r.imu, r.gps) + "; " +
                    (dateless ? "times of day only, from " + UtcText(r.first_s(), "%H:%M:%S")
                              : UtcText(r.first_s(), "%Y-%m-%d %H:%M:%S")) +
                    " UTC, " + dur);
  }
  return lines;
}

Status RequireOneRecording(const RecordingGroups& groups, const std::vector<std::string>& inputs,
                           const std::vector<std::string>& argv) {
  if (groups.recordings.size() <= 1) return Status::Ok();
  const std::string what =
      inputs.size() == 1 ? inputs.front() : "the " + std::to_string(inputs.size()) + " inputs";
  std::string text = what + " holds " + std::to_string(groups.recordings.size()) +
                     " recordings that do not overlap in time; give one:";
  const std::vector<std::string> lines = RecordingLines(groups);
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string command;
    bool replaced = false;
    for (size_t k = 0; k < argv.size(); ++k) {
      const bool input = k > 0 && std::find(inputs.begin(), inputs.end(), argv[k]) != inputs.end();
      if (input && replaced) continue;
      if (input) {
        for (const auto& p : groups.recordings[i].paths()) command += " " + Quote(p);
        replaced = true;
      } else {
        command += " " + Quote(argv[k]);
      }
    }
    text += "\n  " + lines[i] + "\n     " + command.substr(command.empty() ? 0 : 1);
  }
  return Status::Error(text);
}

}  // namespace navfuse
