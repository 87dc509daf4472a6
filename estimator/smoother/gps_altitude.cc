#include "estimator/smoother/gps_altitude.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "drivers/format.h"
#include "estimator/common/local_frame.h"

namespace navfuse {
namespace {

struct AltitudePoint {
  size_t fix = 0;   // index in the drive's fixes
  double t = 0;     // receive time, s
  double path = 0;  // horizontal path from the first point, m
  double alt = 0;   // m
};

std::vector<AltitudePoint> AltitudePoints(const std::vector<GpsFix>& gps) {
  auto usable = [](const GpsFix& f) {
    return std::isfinite(f.t_s) && std::isfinite(f.lat_deg) && std::isfinite(f.lon_deg) &&
           std::isfinite(f.alt_m);
  };
  std::vector<AltitudePoint> p;
  const auto first = std::find_if(gps.begin(), gps.end(), usable);
  if (first == gps.end()) return p;
  const LocalFrame frame(first->lat_deg, first->lon_deg, 0.0);
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < gps.size(); ++i) {
    const GpsFix& f = gps[i];
    if (!usable(f) || (!p.empty() && f.t_s <= p.back().t)) continue;
    const Eigen::Vector2d en = frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
    p.push_back({i, f.t_s, p.empty() ? 0.0 : p.back().path + (en - prev).norm(), f.alt_m});
    prev = en;
  }
  return p;
}

// Whether two points' altitudes agree with a road between them.
bool Agree(const AltitudePoint& a, const AltitudePoint& b, const GpsAltitudeOptions& o) {
  return std::fabs(b.alt - a.alt) <=
         o.max_grade * std::fabs(b.path - a.path) + o.margin_m + o.drift_m_s * std::fabs(b.t - a.t);
}

// Marks in *suspect the points of [lo, hi) outside their longest agreeing run (consecutive
// members at most horizon_s apart); a stretch outside it longer than horizon_s is run again on
// its own.
void MarkOutsideLongestRun(const std::vector<AltitudePoint>& p, size_t lo, size_t hi,
                           const GpsAltitudeOptions& o, std::vector<bool>* suspect) {
  if (hi <= lo) return;
  std::vector<int> length(hi - lo, 1);
  std::vector<long> before(hi - lo, -1);
  for (size_t i = lo; i < hi; ++i)
    for (size_t j = i; j-- > lo && p[i].t - p[j].t <= o.horizon_s;)
      if (length[j - lo] + 1 > length[i - lo] && Agree(p[j], p[i], o)) {
        length[i - lo] = length[j - lo] + 1;
        before[i - lo] = static_cast<long>(j);
      }
  std::vector<bool> in_run(hi - lo, false);
  long at =
      static_cast<long>(lo + (std::max_element(length.begin(), length.end()) - length.begin()));
  for (; at >= 0; at = before[at - lo]) in_run[at - lo] = true;
  for (size_t i = lo; i < hi;) {
    if (in_run[i - lo]) {
      ++i;
      continue;
    }
    size_t end = i;
    while (end < hi && !in_run[end - lo]) ++end;
    if (p[end - 1].t - p[i].t > o.horizon_s)
      MarkOutsideLongestRun(p, i, end, o, suspect);
    else
      for (size_t k = i; k < end; ++k) (*suspect)[p[k].fix] = true;
    i = end;
  }
}

}  // namespace

std::vector<bool> GpsAltitudeSuspects(const std::vector<GpsFix>& gps, const GpsAltitudeOptions& o) {
  std::vector<bool> suspect(gps.size(), false);
  if (!o.check) return suspect;
  const std::vector<AltitudePoint> p = AltitudePoints(gps);
  MarkOutsideLongestRun(p, 0, p.size(), o, &suspect);
  return suspect;
}

std::string GpsAltitudeNote(const std::vector<GpsFix>& gps, const std::vector<bool>& suspect,
                            const GpsAltitudeOptions& o, double t0_s) {
  // The road's altitude at a suspect fix: the trusted fixes' on either side, interpolated.
  std::vector<size_t> trusted;
  for (size_t i = 0; i < gps.size(); ++i)
    if (!suspect[i] && std::isfinite(gps[i].alt_m) && std::isfinite(gps[i].t_s))
      trusted.push_back(i);
  size_t n = 0;
  double worst = 0;
  std::string spans;
  int shown = 0;
  for (size_t i = 0; i < gps.size(); ++i) {
    if (!suspect[i]) continue;
    ++n;
    const auto after = std::lower_bound(trusted.begin(), trusted.end(), i);
    if (after != trusted.end() && after != trusted.begin()) {
      const GpsFix& a = gps[*(after - 1)];
      const GpsFix& b = gps[*after];
      const double u = (gps[i].t_s - a.t_s) / (b.t_s - a.t_s);
      worst = std::max(worst, std::fabs(gps[i].alt_m - (a.alt_m + u * (b.alt_m - a.alt_m))));
    }
    if (i == 0 || !suspect[i - 1]) {
      size_t end = i;
      while (end + 1 < gps.size() && suspect[end + 1]) ++end;
      const std::string span = end == i
                                   ? Printf("%.0f s", gps[i].t_s - t0_s)
                                   : Printf("%.0f-%.0f s", gps[i].t_s - t0_s, gps[end].t_s - t0_s);
      if (shown < 4)
        spans += (shown ? ", " : "") + span;
      else if (shown == 4)
        spans += ", ...";
      ++shown;
    }
  }
  if (n == 0) return "";
  const std::string weight =
      o.suspect_sigma_m > 0 ? Printf("their position sigma raised to %.0f m", o.suspect_sigma_m)
                            : std::string(
                                  "weighted as the others (the GPS factor's Huber loss "
                                  "bounds them)");
  return Printf(
      "GPS: %zu fix%s at altitudes no road allows (%s; up to %.0f m from the road's, which "
      "climbs at most %.0f%%): multipath or a poor constellation, which moves the position too; "
      "%s; the outage figures are also given without them",
      n, n == 1 ? "" : "es", spans.c_str(), worst, 100.0 * o.max_grade, weight.c_str());
}

}  // namespace navfuse
