#include "drivers/drive.h"

#include <algorithm>

namespace navfuse {

const char* StreamName(Stream s) { return s == Stream::kImu ? "imu" : "gps"; }

Drive DriveWindow(const Drive& d, double t0_s, double t1_s) {
  Drive w;
  w.sources = d.sources;
  w.origin = d.origin;
  w.notes = d.notes;
  w.mag_units_found = d.mag_units_found;
  w.reencoded = d.reencoded;
  auto in = [&](double t) { return t >= t0_s && t < t1_s; };
  for (const ImuSample& x : d.imu)
    if (in(x.t_s)) w.imu.push_back(x);
  for (const GpsFix& f : d.gps)
    if (in(f.t_s)) w.gps.push_back(f);
  for (const LogLine& l : d.lines)
    if (in(l.t_ns * 1e-9)) w.lines.push_back(l);
  return w;
}

Drive DriveWithoutLines(const Drive& d) {
  Drive c;
  c.imu = d.imu;
  c.gps = d.gps;
  c.rejects = d.rejects;
  c.sources = d.sources;
  c.origin = d.origin;
  c.comments = d.comments;
  c.notes = d.notes;
  c.mag_units_found = d.mag_units_found;
  c.reencoded = d.reencoded;
  c.no_fix_count = d.no_fix_count;
  c.ignored_sentences = d.ignored_sentences;
  c.duplicates_dropped = d.duplicates_dropped;
  c.time_backwards = d.time_backwards;
  return c;
}

StreamStats ComputeStats(const std::vector<double>& times_s, double gap_threshold_s) {
  StreamStats st;
  st.count = times_s.size();
  if (times_s.empty()) return st;
  st.first_s = times_s.front();
  st.last_s = times_s.back();
  st.duration_s = st.last_s - st.first_s;
  if (st.count > 1 && st.duration_s > 0) st.mean_rate_hz = (st.count - 1) / st.duration_s;
  std::vector<double> dt;
  dt.reserve(times_s.size());
  for (size_t i = 1; i < times_s.size(); ++i) dt.push_back(times_s[i] - times_s[i - 1]);
  if (dt.empty()) return st;
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  st.median_dt_s = sorted[sorted.size() / 2];
  // A gap is longer than the threshold and than 1.5 usual intervals (1 Hz GPS is not gappy).
  double limit = std::max(gap_threshold_s, 1.5 * st.median_dt_s);
  for (size_t i = 0; i < dt.size(); ++i) {
    if (dt[i] > limit) st.gaps.push_back({times_s[i], dt[i]});
  }
  return st;
}

StreamStats ImuStats(const Drive& d, double gap_threshold_s) {
  std::vector<double> t;
  t.reserve(d.imu.size());
  for (const auto& s : d.imu) t.push_back(s.t_s);
  return ComputeStats(t, gap_threshold_s);
}

StreamStats GpsStats(const Drive& d, double gap_threshold_s) {
  std::vector<double> t;
  t.reserve(d.gps.size());
  for (const auto& f : d.gps) t.push_back(f.t_s);
  return ComputeStats(t, gap_threshold_s);
}

}  // namespace navfuse
