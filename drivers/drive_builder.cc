#include "drivers/drive_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <tuple>

#include "drivers/readers.h"
#include "drivers/sentences.h"
#include "drivers/vnymr_memo.h"

namespace navfuse {
namespace {

constexpr size_t kMaxRejectText = 120;
constexpr int kGga = 0, kRmc = 1, kVtg = 2;

std::string Cut(std::string_view text) {
  std::string s(text.substr(0, kMaxRejectText));
  for (char& c : s) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7E) c = '?';
  }
  return s;
}

double NsToS(int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

// "file:line: ", how a note on the receive-time order starts.
std::string OrderAt(const SourceRef& where) {
  return where.file + ":" + std::to_string(where.line) + ": ";
}

// The Unix time of a UTC time of day: the day is the one that puts it nearest to t_ref_s.
double UtcNear(double time_of_day_s, double t_ref_s) {
  if (!std::isfinite(time_of_day_s) || !std::isfinite(t_ref_s)) return kNaN;
  double day = std::round((t_ref_s - time_of_day_s) / 86400.0);
  return day * 86400.0 + time_of_day_s;
}

double DaysFromCivil(int y, int m, int d) {
  // Howard Hinnant's days_from_civil.
  y -= m <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097.0 + static_cast<double>(doe) - 719468.0;
}

const char* MagUnitName(MagUnit u) {
  switch (u) {
    case MagUnit::kGauss:
      return "gauss";
    case MagUnit::kTesla:
      return "tesla";
    case MagUnit::kMicrotesla:
      return "microtesla";
    case MagUnit::kMilligauss:
      return "milligauss";
    case MagUnit::kAuto:
      break;
  }
  return "auto";
}

double ToGauss(MagUnit u) {
  switch (u) {
    case MagUnit::kTesla:
      return 1e4;
    case MagUnit::kMicrotesla:
      return 1e-2;
    case MagUnit::kMilligauss:
      return 1e-3;
    default:
      return 1.0;
  }
}

// The unit of a magnetometer stream from its median magnitude. The Earth's field is 0.25-0.65 G
// and a car's hard iron adds up to ~1 G: in tesla that is ~1e-5..1e-4, in uT 25..150, in mG
// 250..1500.
MagUnit GuessMagUnit(double median_norm) {
  if (!(median_norm > 0)) return MagUnit::kGauss;
  if (median_norm < 0.005) return MagUnit::kTesla;
  if (median_norm < 8.0) return MagUnit::kGauss;
  if (median_norm < 200.0) return MagUnit::kMicrotesla;
  return MagUnit::kMilligauss;
}

// Indices of fixes in receive-time order.
std::vector<size_t> IndicesByTime(const std::vector<GpsFix>& fixes) {
  std::vector<size_t> order(fixes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return fixes[a].t_s < fixes[b].t_s; });
  return order;
}

// The fix nearest in receive time to t_s and nearer than max_dt_s, the first in *fixes of
// equally near ones: what a scan of every fix finds, looking only at those around t_s.
GpsFix* NearestFix(std::vector<GpsFix>* fixes, const std::vector<size_t>& by_time, double t_s,
                   double max_dt_s) {
  const std::vector<GpsFix>& f = *fixes;
  // The window is wider than max_dt_s so that rounding in t_s - max_dt_s loses no candidate.
  auto it = std::lower_bound(by_time.begin(), by_time.end(), t_s - max_dt_s - 1.0,
                             [&](size_t i, double t) { return f[i].t_s < t; });
  GpsFix* best = nullptr;
  size_t best_i = 0;
  double best_dt = max_dt_s;
  for (; it != by_time.end() && f[*it].t_s <= t_s + max_dt_s + 1.0; ++it) {
    double dt = std::fabs(f[*it].t_s - t_s);
    if (dt < best_dt || (best && dt == best_dt && *it < best_i)) {
      best_dt = dt;
      best_i = *it;
      best = &(*fixes)[*it];
    }
  }
  return best;
}

}  // namespace

DriveBuilder::DriveBuilder(Drive* drive) : drive_(drive) {}

DriveBuilder::DriveBuilder(const DriveBuilder& other, Drive* drive)
    : drive_(drive),
      imu_(other.imu_),
      imu_t_ns_(other.imu_t_ns_),
      numeric_imu_(other.numeric_imu_),
      mag_only_(other.mag_only_),
      pending_files_(other.pending_files_),
      memos_(other.memos_),
      nmea_(other.nmea_),
      order_(other.order_),
      lines_from_log_only_(other.lines_from_log_only_),
      time_order_(other.time_order_) {}

bool DriveBuilder::Append(DriveBuilder&& later, Drive&& later_drive) {
  for (const auto& entry : later.time_order_) {
    if (time_order_.count(entry.first)) return false;
  }
  for (const std::string& file : later.pending_files_) {
    if (std::find(pending_files_.begin(), pending_files_.end(), file) != pending_files_.end())
      return false;
  }
  const auto append = [](auto* to, auto&& from) {
    to->insert(to->end(), std::make_move_iterator(from.begin()),
               std::make_move_iterator(from.end()));
  };
  append(&imu_, later.imu_);
  append(&imu_t_ns_, later.imu_t_ns_);
  const uint32_t file_offset = static_cast<uint32_t>(pending_files_.size());
  for (auto* pending : {&later.numeric_imu_, &later.mag_only_}) {
    for (PendingImu& p : *pending) p.file += file_offset;
  }
  append(&numeric_imu_, later.numeric_imu_);
  append(&mag_only_, later.mag_only_);
  append(&pending_files_, later.pending_files_);
  append(&memos_, later.memos_);
  for (PendingNmea& p : later.nmea_) p.order += order_;
  append(&nmea_, later.nmea_);
  order_ += later.order_;
  lines_from_log_only_ = lines_from_log_only_ && later.lines_from_log_only_;
  time_order_.merge(later.time_order_);
  last_order_key_ = nullptr;
  last_order_ = nullptr;

  Drive& d = later_drive;
  append(&drive_->imu, d.imu);
  append(&drive_->gps, d.gps);
  for (auto& c : d.comments)
    drive_->comments.emplace_back(c.first + drive_->lines.size(), c.second);
  append(&drive_->lines, d.lines);
  append(&drive_->rejects, d.rejects);
  for (auto& s : d.sources) AddSource(std::move(s));
  for (auto& o : d.origin) AddOrigin(std::move(o));
  for (auto& n : d.notes) Note(std::move(n));
  if (drive_->mag_units_found.empty()) drive_->mag_units_found = d.mag_units_found;
  drive_->reencoded = drive_->reencoded || d.reencoded;
  drive_->no_fix_count += d.no_fix_count;
  drive_->ignored_sentences += d.ignored_sentences;
  drive_->duplicates_dropped += d.duplicates_dropped;
  drive_->time_backwards += d.time_backwards;
  return true;
}

uint32_t DriveBuilder::PendingFile(const std::string& file) {
  for (size_t i = pending_files_.size(); i-- > 0;) {
    if (pending_files_[i] == file) return static_cast<uint32_t>(i);
  }
  pending_files_.push_back(file);
  return static_cast<uint32_t>(pending_files_.size() - 1);
}

void DriveBuilder::AddSource(std::string path) {
  if (std::find(drive_->sources.begin(), drive_->sources.end(), path) == drive_->sources.end())
    drive_->sources.push_back(std::move(path));
}

void DriveBuilder::Note(std::string note) {
  if (std::find(drive_->notes.begin(), drive_->notes.end(), note) == drive_->notes.end())
    drive_->notes.push_back(std::move(note));
}

void DriveBuilder::AddOrigin(std::string line) {
  if (std::find(drive_->origin.begin(), drive_->origin.end(), line) == drive_->origin.end())
    drive_->origin.push_back(std::move(line));
}

void DriveBuilder::AddLogComment(std::string text) {
  drive_->comments.emplace_back(drive_->lines.size(), std::move(text));
}

void DriveBuilder::Reject(const SourceRef& where, std::string reason, std::string_view text) {
  drive_->rejects.push_back({where.file, where.line, std::move(reason), Cut(text), false});
}

void DriveBuilder::RestoreReject(RejectedLine r) {
  r.in_log = false;
  drive_->rejects.push_back(std::move(r));
}

void DriveBuilder::AddSentence(int64_t t_ns, std::string_view text, const SourceRef& where) {
  lines_from_log_only_ = false;
  AddParsed(t_ns, text, where, true, std::nullopt);
}

void DriveBuilder::AddLogLine(int64_t t_ns, Stream stream, std::string_view text,
                              const SourceRef& where) {
  AddParsed(t_ns, text, where, true, stream);
}

void DriveBuilder::AddParsed(int64_t t_ns, std::string_view text, const SourceRef& where,
                             bool keep_line, std::optional<Stream> stream) {
  // Keep the text as received, without line-end bytes; a reader's sentence also without the
  // Python bytes form a bag export wraps it in (a drive log's line stays byte for byte).
  std::string_view kept = text;
  while (!kept.empty() && (kept.back() == '\n' || kept.back() == '\r')) kept.remove_suffix(1);
  if (!stream) kept = StripBytesRepr(kept);
  SentenceResult r = ParseSentence(kept);
  Stream s =
      stream.value_or(kept.find("VN") != std::string_view::npos ? Stream::kImu : Stream::kGps);
  if (!r) {
    drive_->rejects.push_back(
        {where.file, where.line, r.error, Cut(StripBytesRepr(kept)), keep_line});
  } else if (auto* v = std::get_if<VnymrSentence>(&*r.sentence)) {
    s = stream.value_or(Stream::kImu);
    AddImuSample(t_ns, v->sample, where);
  } else if (auto* g = std::get_if<GgaSentence>(&*r.sentence)) {
    s = stream.value_or(Stream::kGps);
    PendingNmea p{t_ns, order_++, kGga, GpsFix{}, !g->no_fix()};
    p.fix.t_s = NsToS(t_ns);
    p.fix.time_of_day_s = g->time_of_day_s;
    p.fix.lat_deg = g->lat_deg;
    p.fix.lon_deg = g->lon_deg;
    p.fix.alt_m = g->alt_m;
    p.fix.fix_quality = g->fix_quality;
    p.fix.satellites = g->satellites;
    p.fix.hdop = g->hdop;
    nmea_.push_back(p);
    CheckOrder(t_ns, Stream::kGps, where);
  } else if (auto* m = std::get_if<RmcSentence>(&*r.sentence)) {
    s = stream.value_or(Stream::kGps);
    PendingNmea p{t_ns, order_++, kRmc, GpsFix{}, m->valid};
    p.fix.t_s = NsToS(t_ns);
    p.fix.time_of_day_s = m->time_of_day_s;
    p.fix.lat_deg = m->lat_deg;
    p.fix.lon_deg = m->lon_deg;
    p.fix.speed_m_s = m->speed_m_s;
    p.fix.course_deg = m->course_deg;
    if (m->year > 0 && std::isfinite(m->time_of_day_s))
      p.fix.utc_s = DaysFromCivil(m->year, m->month, m->day) * 86400.0 + m->time_of_day_s;
    nmea_.push_back(p);
  } else if (auto* t = std::get_if<VtgSentence>(&*r.sentence)) {
    s = stream.value_or(Stream::kGps);
    PendingNmea p{t_ns, order_++, kVtg, GpsFix{}, std::isfinite(t->speed_m_s)};
    p.fix.t_s = NsToS(t_ns);
    p.fix.speed_m_s = t->speed_m_s;
    p.fix.course_deg = t->course_deg;
    nmea_.push_back(p);
  } else {
    drive_->ignored_sentences++;
  }
  if (keep_line) drive_->lines.push_back({t_ns, s, std::string(kept)});
}

void DriveBuilder::AddImuSample(int64_t t_ns, const ImuSample& sample, const SourceRef& where) {
  imu_.push_back(sample);
  imu_.back().t_s = NsToS(t_ns);
  imu_t_ns_.push_back(t_ns);
  CheckOrder(t_ns, Stream::kImu, where);
}

void DriveBuilder::Reserve(size_t records, size_t numeric_imu) {
  numeric_imu_.reserve(numeric_imu_.size() + numeric_imu);
  drive_->lines.reserve(drive_->lines.size() + records);
  imu_.reserve(imu_.size() + records);
  imu_t_ns_.reserve(imu_t_ns_.size() + records);
}

void DriveBuilder::CheckOrder(int64_t t_ns, Stream stream, const SourceRef& where) {
  const int stream_key = static_cast<int>(stream);
  bool first = false;
  if (!last_order_ || last_order_key_->second != stream_key ||
      last_order_key_->first != where.file) {
    auto [it, inserted] = time_order_.try_emplace({where.file, stream_key});
    last_order_key_ = &it->first;
    last_order_ = &it->second;
    first = inserted;
  }
  OrderState& o = *last_order_;
  if (!first) {
    if (t_ns < o.last_t_ns) {
      if (o.backwards++ == 0) {
        char b[64];
        // In doubles: the difference of two extreme times overflows int64.
        std::snprintf(b, sizeof b, "%.3f s", NsToS(o.last_t_ns) - NsToS(t_ns));
        o.first_backwards = OrderAt(where) + StreamName(stream) + " receive time " + b +
                            " earlier than at line " + std::to_string(o.last_line);
      }
    } else if (t_ns == o.last_t_ns && stream == Stream::kImu) {
      if (o.repeats++ == 0)
        o.first_repeat =
            OrderAt(where) + "imu receive time the same as at line " + std::to_string(o.last_line);
    }
  }
  o.last_t_ns = t_ns;
  o.last_line = where.line;
}

void DriveBuilder::NoteOrder() {
  for (const auto& [key, o] : time_order_) {
    if (o.backwards > 0) {
      Note(o.first_backwards + " (" + std::to_string(o.backwards) + " such line" +
           (o.backwards > 1 ? "s" : "") + " in " + key.first +
           "); samples re-ordered by time, every line kept as received");
    }
    if (o.repeats > 0) {
      Note(o.first_repeat + " (" + std::to_string(o.repeats) + " such line" +
           (o.repeats > 1 ? "s" : "") + " in " + key.first + "); every sample kept");
    }
  }
  time_order_.clear();
  last_order_key_ = nullptr;
  last_order_ = nullptr;
}

void DriveBuilder::AddImu(int64_t t_ns, const ImuSample& s, MagUnit unit, const SourceRef& where) {
  if (memos_.empty()) memos_.push_back(std::make_shared<VnymrMemo>());
  numeric_imu_.push_back({t_ns, s, unit, PendingFile(where.file), where.line});
}

void DriveBuilder::AddMag(int64_t t_ns, const Eigen::Vector3d& mag, MagUnit unit,
                          const SourceRef& where) {
  ImuSample s;
  s.mag_gauss = mag;
  mag_only_.push_back({t_ns, s, unit, PendingFile(where.file), where.line});
}

void DriveBuilder::AddGps(int64_t t_ns, const GpsFix& fix, const SourceRef& where) {
  if (!std::isfinite(fix.lat_deg) || !std::isfinite(fix.lon_deg)) {
    Reject(where, "GPS record without latitude/longitude");
    return;
  }
  if (std::fabs(fix.lat_deg) > 90.0 || std::fabs(fix.lon_deg) > 180.0) {
    Reject(where, "GPS latitude/longitude out of range");
    return;
  }
  if (fix.fix_quality == 0 || (fix.lat_deg == 0.0 && fix.lon_deg == 0.0)) {
    // A position of exactly 0,0 is a receiver without a fix, not a place.
    drive_->no_fix_count++;
    return;
  }
  lines_from_log_only_ = false;
  drive_->reencoded = true;
  GpsFix f = fix;
  f.t_s = NsToS(t_ns);
  AddParsed(t_ns, EncodeGga(f), where, true, Stream::kGps);
  if (f.has_speed() || f.has_course()) AddParsed(t_ns, EncodeRmc(f), where, true, Stream::kGps);
}

void DriveBuilder::JoinMagOnly() {
  if (mag_only_.empty()) return;
  std::stable_sort(mag_only_.begin(), mag_only_.end(),
                   [](const PendingImu& a, const PendingImu& b) { return a.t_ns < b.t_ns; });
  constexpr int64_t kMaxJoinNs = 100'000'000;
  size_t joined = 0;
  for (auto& p : numeric_imu_) {
    if (p.s.mag_gauss.allFinite()) continue;
    auto it = std::lower_bound(mag_only_.begin(), mag_only_.end(), p.t_ns,
                               [](const PendingImu& m, int64_t t) { return m.t_ns < t; });
    const PendingImu* best = nullptr;
    int64_t best_dt = kMaxJoinNs + 1;
    for (auto c : {it, it == mag_only_.begin() ? it : it - 1}) {
      if (c == mag_only_.end()) continue;
      int64_t dt = std::llabs(c->t_ns - p.t_ns);
      if (dt < best_dt) {
        best_dt = dt;
        best = &*c;
      }
    }
    if (!best) continue;
    // The joined value takes the magnetometer's unit (both streams of one recording).
    p.s.mag_gauss =
        best->s.mag_gauss * ToGauss(best->unit == MagUnit::kAuto ? MagUnit::kGauss : best->unit);
    if (best->unit == MagUnit::kAuto) p.unit = MagUnit::kAuto;
    ++joined;
  }
  if (joined > 0) {
    Note("magnetometer messages joined to " + std::to_string(joined) +
         " IMU messages by nearest time");
  }
  mag_only_.clear();
}

// Numeric IMU records: the magnetometer unit settled per file, then re-encoded as sentences.
void DriveBuilder::ReencodeNumericImu() {
  if (numeric_imu_.empty()) return;
  Reserve(numeric_imu_.size());
  lines_from_log_only_ = false;
  drive_->reencoded = true;
  // Per file (pending_files_ names each once).
  const size_t files = pending_files_.size();
  std::vector<std::vector<double>> norms(files);
  for (const auto& p : numeric_imu_) {
    if (p.unit == MagUnit::kAuto && p.s.mag_gauss.allFinite())
      norms[p.file].push_back(p.s.mag_gauss.norm());
  }
  std::vector<MagUnit> unit_of(files, MagUnit::kGauss);
  for (size_t f = 0; f < files; ++f) {
    std::vector<double>& v = norms[f];
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    unit_of[f] = GuessMagUnit(v[v.size() / 2]);
  }
  std::vector<SourceRef> where(files);
  for (size_t f = 0; f < files; ++f) where[f].file = pending_files_[f];
  std::vector<bool> noted(files, false), noted_attitude(files, false);
  // Encodings a copy of this read kept, and where to keep ours while a copy still has to finish.
  std::vector<const VnymrMemo::FileTable*> found(files, nullptr);
  std::vector<VnymrMemo::FileTable*> keep(files, nullptr);
  for (size_t f = 0; f < files; ++f) {
    for (const auto& memo : memos_) {
      if (!found[f]) found[f] = memo->Find(pending_files_[f]);
    }
    if (memos_.size() == 1 && memos_[0].use_count() > 1)
      keep[f] = memos_[0]->Table(pending_files_[f]);
  }
  for (auto& p : numeric_imu_) {
    MagUnit u = p.unit;
    bool detected = false;
    if (u == MagUnit::kAuto) {
      u = unit_of[p.file];
      detected = true;
    }
    SourceRef& at = where[p.file];
    at.line = p.line;
    if (!noted[p.file]) {
      noted[p.file] = true;
      std::string what = std::string(MagUnitName(u)) +
                         (u == MagUnit::kGauss ? "" : " (converted to gauss)") +
                         (detected ? ", detected from the field magnitude" : ", as given");
      Note(at.file + ": magnetometer in " + what);
      if (drive_->mag_units_found.find(MagUnitName(u)) == std::string::npos) {
        if (!drive_->mag_units_found.empty()) drive_->mag_units_found += ", ";
        drive_->mag_units_found += MagUnitName(u);
      }
    }
    ImuSample s = p.s;
    s.mag_gauss *= ToGauss(u);
    if (!s.gyro_rad_s.allFinite() || !s.accel_m_s2.allFinite() || !s.mag_gauss.allFinite()) {
      Reject(at, "IMU record with a missing or non-numeric gyro/accel/mag value");
      continue;
    }
    if (!s.has_attitude()) {
      s.yaw_rad = s.pitch_rad = s.roll_rad = 0.0;
      if (!noted_attitude[p.file])
        Note(at.file + ": no attitude in the recording; VNYMR yaw/pitch/roll written as 0");
      noted_attitude[p.file] = true;
    }
    // What parsing the sentence back gives, without parsing it where the encoder knows.
    EncodedVnymr e = EncodeVnymrOnce(s, p.line, found[p.file], keep[p.file]);
    if (e.sample) {
      AddImuSample(p.t_ns, *e.sample, at);
      drive_->lines.push_back({p.t_ns, Stream::kImu, std::move(e.text)});
    } else {
      AddParsed(p.t_ns, e.text, at, true, Stream::kImu);
    }
  }
  numeric_imu_ = {};
  memos_.clear();
}

void DriveBuilder::SortImuByReceiveTime() {
  size_t backwards = 0;
  for (size_t i = 1; i < imu_t_ns_.size(); ++i) {
    if (imu_t_ns_[i] < imu_t_ns_[i - 1]) ++backwards;
  }
  drive_->time_backwards += backwards;
  if (backwards == 0) return;  // in order, the usual case
  std::vector<size_t> order(imu_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [this](size_t a, size_t b) { return imu_t_ns_[a] < imu_t_ns_[b]; });
  std::vector<ImuSample> sorted;
  sorted.reserve(imu_.size());
  for (size_t i : order) sorted.push_back(imu_[i]);
  imu_.swap(sorted);
}

void DriveBuilder::FinishImu() {
  // Samples parsed so far came from $VNYMR sentences, which are in gauss by definition.
  if (!imu_.empty()) drive_->mag_units_found = "gauss";
  JoinMagOnly();
  ReencodeNumericImu();
  SortImuByReceiveTime();
  if (drive_->imu.empty()) {
    drive_->imu = std::move(imu_);
  } else {
    drive_->imu.insert(drive_->imu.end(), imu_.begin(), imu_.end());
  }
  imu_ = {};
  imu_t_ns_ = {};
  auto by_time = [](const ImuSample& a, const ImuSample& b) { return a.t_s < b.t_s; };
  if (!std::is_sorted(drive_->imu.begin(), drive_->imu.end(), by_time))
    std::stable_sort(drive_->imu.begin(), drive_->imu.end(), by_time);
}

void DriveBuilder::FinishGps() {
  size_t gga_count = 0;
  for (const auto& p : nmea_) gga_count += p.kind == kGga;
  for (size_t i = 1; i < nmea_.size(); ++i) {
    if (nmea_[i].t_ns < nmea_[i - 1].t_ns) drive_->time_backwards++;
  }
  // Fixes: from GGA, or from RMC where the recording has no GGA at all.
  std::vector<GpsFix> fixes;
  std::multimap<long long, size_t> by_tod;  // time of day in ms -> fix index
  for (const auto& p : nmea_) {
    bool base = p.kind == kGga || (p.kind == kRmc && gga_count == 0);
    if (!base) continue;
    if (!p.valid) {
      drive_->no_fix_count++;
      continue;
    }
    GpsFix f = p.fix;
    if (p.kind == kRmc) f.fix_quality = 1;
    if (std::isfinite(f.time_of_day_s))
      by_tod.emplace(std::llround(f.time_of_day_s * 1000.0), fixes.size());
    fixes.push_back(f);
  }
  // Merge RMC and VTG into the GGA of the same fix time (VTG has none: nearest receive time).
  std::vector<size_t> by_time;  // for VTG, made when the first comes
  for (const auto& p : nmea_) {
    if (p.kind == kGga || !p.valid || (p.kind == kRmc && gga_count == 0)) continue;
    GpsFix* best = nullptr;
    double best_dt = p.kind == kRmc ? 5.0 : 0.6;
    if (p.kind == kRmc && std::isfinite(p.fix.time_of_day_s)) {
      auto range = by_tod.equal_range(std::llround(p.fix.time_of_day_s * 1000.0));
      for (auto it = range.first; it != range.second; ++it) {
        double dt = std::fabs(fixes[it->second].t_s - p.fix.t_s);
        if (dt < best_dt) {
          best_dt = dt;
          best = &fixes[it->second];
        }
      }
    } else if (p.kind == kVtg) {
      if (by_time.size() != fixes.size()) by_time = IndicesByTime(fixes);
      best = NearestFix(&fixes, by_time, p.fix.t_s, best_dt);
    }
    if (!best) continue;
    if (std::isfinite(p.fix.speed_m_s)) best->speed_m_s = p.fix.speed_m_s;
    if (std::isfinite(p.fix.course_deg)) best->course_deg = p.fix.course_deg;
    if (std::isfinite(p.fix.utc_s)) best->utc_s = p.fix.utc_s;
  }
  for (auto& f : fixes) {
    if (!std::isfinite(f.utc_s)) f.utc_s = UtcNear(f.time_of_day_s, f.t_s);
  }
  std::stable_sort(fixes.begin(), fixes.end(),
                   [](const GpsFix& a, const GpsFix& b) { return a.t_s < b.t_s; });
  // Repeated rows of one fix (bag exports that published each fix several times): same fix
  // time and position within a few seconds of each other. Frozen fixes with new fix times stay.
  std::vector<GpsFix> unique;
  unique.reserve(fixes.size());
  for (const auto& f : fixes) {
    bool dup = false;
    for (auto it = unique.rbegin(); it != unique.rend() && f.t_s - it->t_s < 3.0; ++it) {
      bool same_time = (std::isfinite(f.time_of_day_s) && std::isfinite(it->time_of_day_s))
                           ? std::fabs(f.time_of_day_s - it->time_of_day_s) < 1e-3
                           : f.t_s == it->t_s;
      if (same_time && f.lat_deg == it->lat_deg && f.lon_deg == it->lon_deg) {
        dup = true;
        break;
      }
    }
    if (dup) {
      drive_->duplicates_dropped++;
    } else {
      unique.push_back(f);
    }
  }
  drive_->gps.insert(drive_->gps.end(), unique.begin(), unique.end());
  std::stable_sort(drive_->gps.begin(), drive_->gps.end(),
                   [](const GpsFix& a, const GpsFix& b) { return a.t_s < b.t_s; });
  nmea_.clear();
}

void DriveBuilder::Finish() {
  FinishImu();
  FinishGps();
  if (!lines_from_log_only_) {
    // Merged inputs: comment positions no longer mean anything; keep them at the top.
    for (auto& c : drive_->comments) c.first = 0;
    auto by_time = [](const LogLine& a, const LogLine& b) { return a.t_ns < b.t_ns; };
    if (!std::is_sorted(drive_->lines.begin(), drive_->lines.end(), by_time))
      std::stable_sort(drive_->lines.begin(), drive_->lines.end(), by_time);
  }
  // Longitudes that lost their sign (numbers-only GPS): checked against the gyro.
  CheckGpsHandedness(drive_);
  if (drive_->duplicates_dropped > 0) {
    Note(std::to_string(drive_->duplicates_dropped) +
         " repeated GPS rows (same fix time and position) dropped");
  }
  NoteOrder();
  if (drive_->time_backwards > 0) {
    Note(std::to_string(drive_->time_backwards) +
         " samples had a receive time earlier than the one before; streams were re-ordered");
  }
}

}  // namespace navfuse
