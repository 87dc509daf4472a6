// The baseline's metrics against GPS: heading error against course, dead-reckoning error.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "estimator/classical/baseline.h"
#include "estimator/classical/series.h"
#include "estimator/common/numeric.h"

namespace navfuse {

std::vector<std::pair<std::string, const std::vector<double>*>> HeadingEstimates(
    const BaselineSeries& s) {
  std::vector<std::pair<std::string, const std::vector<double>*>> out = {
      {"raw_mag", &s.mag_heading_raw_rad},
      {"calibrated_mag", &s.mag_heading_cal_rad},
      {"gyro", &s.gyro_heading_rad},
      {"filter", &s.filter_heading_rad}};
  if (std::any_of(s.vn_yaw_rad.begin(), s.vn_yaw_rad.end(),
                  [](double x) { return std::isfinite(x); }))
    out.emplace_back("vn100_yaw", &s.vn_yaw_rad);
  return out;
}

namespace {

// RMS of (heading at t - course) over the pairs, one constant offset removed.
HeadingError HeadingErrorOver(const std::vector<double>& t_s,
                              const std::vector<double>& heading_rad,
                              const std::vector<std::pair<double, double>>& time_course) {
  HeadingError e;
  std::vector<double> d;
  for (const auto& [t, course] : time_course) {
    const double h = InterpAngle(t_s, heading_rad, t);
    if (std::isfinite(h) && std::isfinite(course)) d.push_back(WrapAngle(h - course));
  }
  e.count = d.size();
  if (d.empty()) return e;
  double off = CircularMean(d);
  double sum2 = 0, mx = 0;
  for (double x : d) {
    double r = WrapAngle(x - off);
    sum2 += r * r;
    mx = std::max(mx, std::abs(r));
  }
  e.offset_deg = off / kDeg;
  e.rms_deg = std::sqrt(sum2 / d.size()) / kDeg;
  e.max_abs_deg = mx / kDeg;
  return e;
}

}  // namespace

HeadingError HeadingErrorAgainstCourse(const std::vector<double>& t_s,
                                       const std::vector<double>& heading_rad, const GpsSeries& gps,
                                       double min_speed_m_s) {
  std::vector<std::pair<double, double>> tc;
  for (size_t i = 0; i < gps.t_s.size(); ++i)
    if (gps.speed_m_s[i] > min_speed_m_s && std::isfinite(gps.course_rad[i]))
      tc.emplace_back(gps.t_s[i], gps.course_rad[i]);
  return HeadingErrorOver(t_s, heading_rad, tc);
}

HeadingError HeadingErrorAgainstAxleCourse(const std::vector<double>& t_s,
                                           const std::vector<double>& heading_rad,
                                           const GpsSeries& gps, double min_speed_m_s,
                                           const AxleCourse& axle) {
  std::vector<std::pair<double, double>> tc;
  for (size_t i = 0; i < gps.t_s.size(); ++i) {
    const double v = gps.speed_m_s[i];
    if (!(v > min_speed_m_s) || !std::isfinite(gps.course_rad[i])) continue;
    const double t = gps.t_s[i] - axle.time_offset_s;
    const double omega = InterpLinear(axle.rate_t_s, axle.rate_rad_s, t);
    if (!std::isfinite(omega)) continue;
    tc.emplace_back(t, gps.course_rad[i] - std::atan2(omega * axle.antenna_x_m, v));
  }
  return HeadingErrorOver(t_s, heading_rad, tc);
}

DeadReckoningError DeadReckoningErrorAgainstGps(const std::vector<double>& t_s,
                                                const std::vector<double>& east_m,
                                                const std::vector<double>& north_m,
                                                const GpsSeries& gps, double start_s) {
  DeadReckoningError e;
  e.start_s = start_s;
  double dist = 0, sum2_60 = 0;
  size_t n60 = 0;
  double best60 = 1e9, best120 = 1e9;
  size_t prev = SIZE_MAX;
  for (size_t i = 0; i < gps.t_s.size(); ++i) {
    double t = gps.t_s[i];
    if (t < start_s) continue;
    double ee = InterpLinear(t_s, east_m, t), nn = InterpLinear(t_s, north_m, t);
    if (!std::isfinite(ee) || !std::isfinite(nn)) continue;
    double err = std::hypot(ee - gps.east_m[i], nn - gps.north_m[i]);
    if (prev != SIZE_MAX) {
      dist += std::hypot(gps.east_m[i] - gps.east_m[prev], gps.north_m[i] - gps.north_m[prev]);
    }
    prev = i;
    double since = t - start_s;
    if (since <= 60.0) {
      sum2_60 += err * err;
      ++n60;
    }
    if (std::abs(since - 60.0) < best60 && std::abs(since - 60.0) < 1.5) {
      best60 = std::abs(since - 60.0);
      e.at_60_s_m = err;
    }
    if (std::abs(since - 120.0) < best120 && std::abs(since - 120.0) < 1.5) {
      best120 = std::abs(since - 120.0);
      e.at_120_s_m = err;
    }
    e.at_end_m = err;
  }
  if (n60) e.rms_first_60_s_m = std::sqrt(sum2_60 / n60);
  e.distance_m = dist;
  if (dist > 0) e.end_percent_of_distance = 100.0 * e.at_end_m / dist;
  return e;
}

double EndToStartErrorAgainstGps(const std::vector<double>& t_s, const std::vector<double>& east_m,
                                 const std::vector<double>& north_m, const GpsSeries& gps) {
  size_t first = SIZE_MAX, last = SIZE_MAX;
  double e0 = kNaN, n0 = kNaN, e1 = kNaN, n1 = kNaN;
  for (size_t i = 0; i < gps.t_s.size(); ++i) {
    const double e = InterpLinear(t_s, east_m, gps.t_s[i]);
    const double n = InterpLinear(t_s, north_m, gps.t_s[i]);
    if (!std::isfinite(e) || !std::isfinite(n) || !std::isfinite(gps.east_m[i])) continue;
    if (first == SIZE_MAX) {
      first = i;
      e0 = e;
      n0 = n;
    }
    last = i;
    e1 = e;
    n1 = n;
  }
  if (first == SIZE_MAX || first == last) return kNaN;
  const double de = (e1 - e0) - (gps.east_m[last] - gps.east_m[first]);
  const double dn = (n1 - n0) - (gps.north_m[last] - gps.north_m[first]);
  return std::hypot(de, dn);
}

double GpsEndToStartDistance(const GpsSeries& gps) {
  std::vector<size_t> fixes;
  for (size_t i = 0; i < gps.t_s.size(); ++i)
    if (std::isfinite(gps.east_m[i]) && std::isfinite(gps.north_m[i])) fixes.push_back(i);
  if (fixes.empty()) return kNaN;
  const size_t a = fixes.front(), b = fixes.back();
  return std::hypot(gps.east_m[b] - gps.east_m[a], gps.north_m[b] - gps.north_m[a]);
}

}  // namespace navfuse
