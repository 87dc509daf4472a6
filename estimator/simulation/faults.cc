#include "estimator/simulation/faults.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "drivers/drive_builder.h"
#include "drivers/sentences.h"
#include "estimator/common/local_frame.h"

namespace navfuse {
namespace {

bool In(double t, double a, double b) { return t >= a && t < b; }

int64_t ToNs(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e9)); }

InjectedFault Fault(std::string kind, double a, double b, size_t count) {
  InjectedFault f;
  f.kind = std::move(kind);
  f.t_begin_s = a;
  f.t_end_s = b;
  f.count = count;
  return f;
}

}  // namespace

InjectedFault InjectGpsJump(Drive* d, double t_begin_s, double length_s,
                            const Eigen::Vector2d& offset_en_m) {
  const double t_end = t_begin_s + length_s;
  size_t n = 0;
  double first = kNaN, last = kNaN;
  for (GpsFix& f : d->gps) {
    if (!In(f.t_s, t_begin_s, t_end)) continue;
    // A frame at the fix itself, so that the offset is metres on the ground wherever it is.
    const LocalFrame frame(f.lat_deg, f.lon_deg, 0.0);
    const Eigen::Vector3d g =
        frame.ToGeodetic(Eigen::Vector3d(offset_en_m.x(), offset_en_m.y(), 0));
    f.lat_deg = g.x();
    f.lon_deg = g.y();
    if (n == 0) first = f.t_s;
    last = f.t_s;
    ++n;
  }
  return Fault("gps_jump", first, last, n);
}

InjectedFault InjectFrozenGps(Drive* d, double t_begin_s, double length_s) {
  auto it = std::find_if(d->gps.begin(), d->gps.end(),
                         [&](const GpsFix& f) { return f.t_s >= t_begin_s; });
  if (it == d->gps.end()) return Fault("gps_frozen", kNaN, kNaN, 0);
  const GpsFix held = *it;
  size_t n = 0;
  double last = held.t_s;
  for (++it; it != d->gps.end() && it->t_s < held.t_s + length_s; ++it) {
    GpsFix f = held;
    f.t_s = it->t_s;
    f.utc_s = it->utc_s;
    f.time_of_day_s = it->time_of_day_s;
    *it = f;
    last = f.t_s;
    ++n;
  }
  return Fault("gps_frozen", held.t_s, last, n);
}

InjectedFault InjectGpsDropout(Drive* d, double t_begin_s, double length_s) {
  const double t_end = t_begin_s + length_s;
  const size_t before = d->gps.size();
  d->gps.erase(std::remove_if(d->gps.begin(), d->gps.end(),
                              [&](const GpsFix& f) { return In(f.t_s, t_begin_s, t_end); }),
               d->gps.end());
  return Fault("gps_dropout", t_begin_s, t_end, before - d->gps.size());
}

InjectedFault InjectImuGap(Drive* d, double t_begin_s, double length_s) {
  const double t_end = t_begin_s + length_s;
  const size_t before = d->imu.size();
  d->imu.erase(std::remove_if(d->imu.begin(), d->imu.end(),
                              [&](const ImuSample& s) { return In(s.t_s, t_begin_s, t_end); }),
               d->imu.end());
  return Fault("imu_gap", t_begin_s, t_end, before - d->imu.size());
}

InjectedFault InjectMagDisturbance(Drive* d, double t_begin_s, double length_s,
                                   const Eigen::Vector3d& field_gauss) {
  const double t_end = t_begin_s + length_s;
  size_t n = 0;
  for (ImuSample& s : d->imu) {
    if (!In(s.t_s, t_begin_s, t_end)) continue;
    s.mag_gauss += field_gauss;
    ++n;
  }
  return Fault("mag_disturbance", t_begin_s, t_end, n);
}

InjectedFault RemoveAllGps(Drive* d) {
  const double a = d->gps.empty() ? kNaN : d->gps.front().t_s;
  const double b = d->gps.empty() ? kNaN : d->gps.back().t_s;
  const size_t n = d->gps.size();
  d->gps.clear();
  d->lines.erase(std::remove_if(d->lines.begin(), d->lines.end(),
                                [](const LogLine& l) { return l.stream == Stream::kGps; }),
                 d->lines.end());
  return Fault("no_gps", a, b, n);
}

InjectedFault InjectDuplicateLines(Drive* d, double t_begin_s, double length_s, int every_nth) {
  const int64_t a = ToNs(t_begin_s), b = ToNs(t_begin_s + length_s);
  std::vector<LogLine> out;
  out.reserve(d->lines.size() + d->lines.size() / std::max(1, every_nth) + 1);
  size_t n = 0, k = 0;
  for (const LogLine& l : d->lines) {
    out.push_back(l);
    if (l.stream != Stream::kImu || l.t_ns < a || l.t_ns >= b) continue;
    if (k++ % std::max(1, every_nth) == 0) {
      out.push_back(l);
      ++n;
    }
  }
  d->lines = std::move(out);
  RebuildSamplesFromLines(d);
  return Fault("duplicate_time", t_begin_s, t_begin_s + length_s, n);
}

InjectedFault InjectOutOfOrderLines(Drive* d, double t_begin_s, double length_s, int every_nth) {
  const int64_t a = ToNs(t_begin_s), b = ToNs(t_begin_s + length_s);
  std::vector<size_t> imu;
  for (size_t i = 0; i < d->lines.size(); ++i) {
    const LogLine& l = d->lines[i];
    if (l.stream == Stream::kImu && l.t_ns >= a && l.t_ns < b) imu.push_back(i);
  }
  size_t n = 0;
  for (size_t k = 0; k + 1 < imu.size(); ++k) {
    if (k % std::max(1, every_nth) != 0) continue;
    std::swap(d->lines[imu[k]].t_ns, d->lines[imu[k + 1]].t_ns);
    ++n;
    ++k;  // a pair at a time
  }
  RebuildSamplesFromLines(d);
  return Fault("out_of_order", t_begin_s, t_begin_s + length_s, n);
}

InjectedFault InjectClockJumpBack(Drive* d, double t_s, double jump_s) {
  const int64_t at = ToNs(t_s), jump = ToNs(jump_s);
  size_t n = 0;
  for (LogLine& l : d->lines) {
    if (l.t_ns < at) continue;
    l.t_ns -= jump;
    ++n;
  }
  RebuildSamplesFromLines(d);
  // On the stamped axis the samples of [t_s - jump, t_s) and of [t_s, t_s + jump) now overlap.
  return Fault("time_backwards", t_s - jump_s, t_s, n);
}

void RebuildSamplesFromLines(Drive* d, const std::string& source) {
  Drive out;
  out.sources = d->sources;
  out.origin = d->origin;
  out.notes = d->notes;
  DriveBuilder b(&out);
  for (size_t i = 0; i < d->lines.size(); ++i) {
    const LogLine& l = d->lines[i];
    b.AddLogLine(l.t_ns, l.stream, l.text, SourceRef{source, static_cast<int64_t>(i + 1)});
  }
  b.Finish();
  *d = std::move(out);
}

void ReencodeLines(Drive* d) {
  d->lines.clear();
  d->lines.reserve(d->imu.size() + 2 * d->gps.size());
  for (const ImuSample& s : d->imu) d->lines.push_back({ToNs(s.t_s), Stream::kImu, EncodeVnymr(s)});
  for (const GpsFix& f : d->gps) {
    d->lines.push_back({ToNs(f.t_s), Stream::kGps, EncodeGga(f)});
    if (f.has_speed() || f.has_course())
      d->lines.push_back({ToNs(f.t_s), Stream::kGps, EncodeRmc(f)});
  }
  std::stable_sort(d->lines.begin(), d->lines.end(),
                   [](const LogLine& x, const LogLine& y) { return x.t_ns < y.t_ns; });
  d->reencoded = true;
}

SimulatorOptions CleanOptions(SimulatorOptions o) {
  o.gps_outlier_probability = 0.0;
  o.gps_frozen_probability = 0.0;
  o.gps_dropout_start_fraction = -1.0;
  o.imu_drop_probability = 0.0;
  o.mag_disturbances = 0;
  return o;
}

SimulatorOptions NoCirclesOptions(SimulatorOptions o) {
  o.circles = 0;
  return o;
}

SimulatorOptions NeverMovingOptions(SimulatorOptions o) {
  // The simulator cuts the drive at duration_s: a rest longer than that never ends.
  o.start_rest_s = o.duration_s + 10.0;
  return o;
}

}  // namespace navfuse
