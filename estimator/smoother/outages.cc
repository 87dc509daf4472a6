#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "estimator/smoother/smoother.h"

// Outage evaluation (smoother.h): the drive solved again without the fixes in windows, and the
// solution's antenna track compared with the fixes left out.
namespace navfuse {

std::vector<std::pair<double, double>> OutageWindows(const Drive& drive, const OutageOptions& o) {
  std::vector<std::pair<double, double>> w;
  double first = kNaN, last = kNaN;
  for (const GpsFix& f : drive.gps) {
    if (!std::isfinite(f.t_s) || !std::isfinite(f.lat_deg)) continue;
    if (!std::isfinite(first)) first = f.t_s;
    last = f.t_s;
  }
  if (!std::isfinite(first) || o.period_s <= 0 || o.length_s <= 0 || o.length_s >= o.period_s)
    return w;
  for (int i = 1;; ++i) {
    const double end = first + o.offset_s + i * o.period_s;
    if (end > last - o.margin_s) break;
    w.emplace_back(end - o.length_s, end);
  }
  return w;
}

void SumOutageWindows(OutageResult* result) {
  double sum2 = 0, dsum2 = 0, tsum2 = 0, dtsum2 = 0, max_sum = 0, dmax_sum = 0, dist = 0, ddist = 0;
  size_t n = 0, dn = 0, dtn = 0;
  result->trusted_fixes = 0;
  result->max_m = result->dr_max_m = kNaN;
  for (const OutageWindow& w : result->windows) {
    if (w.trusted_fixes > 0) tsum2 += w.trusted_rms_m * w.trusted_rms_m * w.trusted_fixes;
    if (w.dr_trusted_fixes > 0)
      dtsum2 += w.dr_trusted_rms_m * w.dr_trusted_rms_m * w.dr_trusted_fixes;
    result->trusted_fixes += w.trusted_fixes;
    dtn += w.dr_trusted_fixes;
    if (w.fixes == 0) continue;
    sum2 += w.rms_m * w.rms_m * w.fixes;
    n += w.fixes;
    max_sum += w.max_m;
    dist += w.distance_m;
    result->max_m = std::isfinite(result->max_m) ? std::max(result->max_m, w.max_m) : w.max_m;
    if (w.dr_fixes == 0) continue;
    dsum2 += w.dr_rms_m * w.dr_rms_m * w.dr_fixes;
    dn += w.dr_fixes;
    dmax_sum += w.dr_max_m;
    ddist += w.distance_m;
    result->dr_max_m =
        std::isfinite(result->dr_max_m) ? std::max(result->dr_max_m, w.dr_max_m) : w.dr_max_m;
  }
  result->rms_m = n > 0 ? std::sqrt(sum2 / n) : kNaN;
  result->trusted_rms_m =
      result->trusted_fixes > 0 ? std::sqrt(tsum2 / result->trusted_fixes) : kNaN;
  result->dr_trusted_rms_m = dtn > 0 ? std::sqrt(dtsum2 / dtn) : kNaN;
  double w1 = 0, w2 = 0;
  size_t nw = 0;
  for (const OutageWindow& w : result->windows) {
    if (w.fixes == 0) continue;
    w1 += w.rms_m;
    w2 += w.rms_m * w.rms_m;
    ++nw;
  }
  if (nw >= 2) {
    const double var = std::max(0.0, (w2 - w1 * w1 / nw) / (nw - 1.0));
    result->rms_sigma_m = std::sqrt(var / nw);
  }
  result->dr_rms_m = dn > 0 ? std::sqrt(dsum2 / dn) : kNaN;
  result->percent_of_distance = dist > 1 ? 100.0 * max_sum / dist : kNaN;
  result->dr_percent_of_distance = ddist > 1 ? 100.0 * dmax_sum / ddist : kNaN;
}

Status OutageSolveOptions(const Drive& drive, const SmootherOptions& options,
                          const OutageOptions& outage, SmootherOptions* o) {
  *o = options;
  o->gps_excluded_s = OutageWindows(drive, outage);
  if (o->gps_excluded_s.empty())
    return Status::Error("outage: the drive is too short for one " +
                         std::to_string(outage.length_s) + " s window every " +
                         std::to_string(outage.period_s) + " s");
  o->marginals.compute_trajectory_sigma = false;
  o->marginals.compute_covariance = false;
  return Status::Ok();
}

Status EvaluateOutages(const Drive& drive, const SmootherOptions& options,
                       const SmootherPrior* prior, const SmootherInitialValues* initial,
                       const OutageOptions& outage, const DeadReckoningTrack& dr,
                       const SmootherProgressCallback& progress, OutageResult* result) {
  *result = OutageResult{};
  SmootherOptions o;
  const Status st = OutageSolveOptions(drive, options, outage, &o);
  if (!st.ok()) return st;
  return EvaluateOutages(drive, PrepareSmootherInput(drive, o), prior, initial, dr, progress,
                         result);
}

Status EvaluateOutages(const Drive& drive, SmootherInput input, const SmootherPrior* prior,
                       const SmootherInitialValues* initial, const DeadReckoningTrack& dr,
                       const SmootherProgressCallback& progress, OutageResult* result) {
  *result = OutageResult{};
  const std::vector<std::pair<double, double>> windows = input.options.gps_excluded_s;
  Status st = RunSmoother(std::move(input), prior, initial, progress, &result->solution);
  if (!st.ok()) return st;
  const SmootherResult& sol = result->solution;
  const std::vector<bool>& suspect = sol.gps_altitude_suspect;
  const double tau = sol.calibration.gps_time_offset_s;
  auto dr_at = [&](double t, Eigen::Vector2d* p) {
    if (dr.t_s.size() < 2 || t < dr.t_s.front() || t > dr.t_s.back()) return false;
    const size_t i = std::min(
        dr.t_s.size() - 2, static_cast<size_t>(std::upper_bound(dr.t_s.begin(), dr.t_s.end(), t) -
                                               dr.t_s.begin() - 1));
    const double f = (t - dr.t_s[i]) / (dr.t_s[i + 1] - dr.t_s[i]);
    *p = Eigen::Vector2d(dr.east_m[i] + f * (dr.east_m[i + 1] - dr.east_m[i]),
                         dr.north_m[i] + f * (dr.north_m[i + 1] - dr.north_m[i]));
    return std::isfinite(p->x()) && std::isfinite(p->y());
  };
  result->dead_reckoning_method =
      dr.t_s.empty() ? "none"
                     : "the baseline's dead-reckoned track (complementary-filter heading, "
                       "accel speed), started at the smoother's position at the window start";
  const LocalFrame& frame = sol.frame;
  for (const auto& w : windows) {
    OutageWindow ow;
    ow.start_s = w.first;
    ow.end_s = w.second;
    double s2 = 0, ds2 = 0, ts2 = 0, dts2 = 0, mx = 0, dmx = 0;
    Eigen::Vector2d prev = Eigen::Vector2d::Constant(kNaN);
    const Eigen::Vector2d start = AntennaPositionAt(sol, w.first - tau);
    Eigen::Vector2d dr0;
    const bool have_dr = dr_at(w.first - tau, &dr0);
    for (size_t i = 0; i < drive.gps.size(); ++i) {
      const GpsFix& f = drive.gps[i];
      if (!std::isfinite(f.t_s) || f.t_s < w.first || f.t_s > w.second) continue;
      const Eigen::Vector2d z = frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
      if (std::isfinite(prev.x())) ow.distance_m += (z - prev).norm();
      prev = z;
      const double e = (AntennaPositionAt(sol, f.t_s - tau) - z).norm();
      s2 += e * e;
      mx = std::max(mx, e);
      ++ow.fixes;
      const bool trusted = i >= suspect.size() || !suspect[i];
      if (trusted) {
        ts2 += e * e;
        ++ow.trusted_fixes;
      }
      Eigen::Vector2d d;
      if (have_dr && dr_at(f.t_s - tau, &d)) {
        const double de = (start + (d - dr0) - z).norm();
        ds2 += de * de;
        dmx = std::max(dmx, de);
        ++ow.dr_fixes;
        const bool trusted = i >= suspect.size() || !suspect[i];
        if (trusted) {
          dts2 += de * de;
          ++ow.dr_trusted_fixes;
        }
      }
    }
    if (ow.fixes == 0) continue;
    ow.rms_m = std::sqrt(s2 / ow.fixes);
    if (ow.trusted_fixes > 0) ow.trusted_rms_m = std::sqrt(ts2 / ow.trusted_fixes);
    if (ow.dr_trusted_fixes > 0) ow.dr_trusted_rms_m = std::sqrt(dts2 / ow.dr_trusted_fixes);
    ow.max_m = mx;
    ow.percent_of_distance = ow.distance_m > 1 ? 100.0 * mx / ow.distance_m : kNaN;
    if (ow.dr_fixes > 0) {
      ow.dr_rms_m = std::sqrt(ds2 / ow.dr_fixes);
      ow.dr_max_m = dmx;
      ow.dr_percent_of_distance = ow.distance_m > 1 ? 100.0 * dmx / ow.distance_m : kNaN;
    }
    result->windows.push_back(ow);
  }
  SumOutageWindows(result);
  return Status::Ok();
}

}  // namespace navfuse
