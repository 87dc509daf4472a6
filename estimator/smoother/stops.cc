#include "estimator/smoother/stops.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivers/format.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace smoother {
namespace {

// Per knot, over the stationary window: the IMU's vibration (larger std of a_x, a_y), the yaw
// rate's mean and std, and what a fix near says (1 slow, 0 moving, -1 none near).
struct Stillness {
  std::vector<double> vib, rate_mean, rate_sd;
  std::vector<int> gps_slow;
};

Stillness MeasureStillness(const SmootherOptions& o, const Prepared* p) {
  const int K = p->num_knots;
  const double dt = p->dt;
  Stillness m;
  // Per knot: the IMU's stillness and what a nearby fix says (1 slow, 0 moving, -1 none).
  const double half = 0.5 * o.stops.stationary_window_s;
  size_t lo = 0, fi = 0;
  m.vib.assign(K, kNaN);
  m.rate_mean.assign(K, kNaN);
  m.rate_sd.assign(K, kNaN);
  m.gps_slow.assign(K, -1);
  std::vector<double>& vib = m.vib;
  std::vector<double>& rate_mean = m.rate_mean;
  std::vector<double>& rate_sd = m.rate_sd;
  std::vector<int>& gps_slow = m.gps_slow;
  for (int k = 0; k < K; ++k) {
    const double tk = k * dt;
    while (lo < p->imu.size() && p->imu[lo].t < tk - half) ++lo;
    double s1 = 0, s2 = 0, x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    int n = 0;
    for (size_t i = lo; i < p->imu.size() && p->imu[i].t <= tk + half; ++i) {
      const ImuPoint& q = p->imu[i];
      s1 += q.yaw_rate;
      s2 += q.yaw_rate * q.yaw_rate;
      x1 += q.ax;
      x2 += q.ax * q.ax;
      y1 += q.ay;
      y2 += q.ay * q.ay;
      ++n;
    }
    if (n < o.stops.min_window_samples) continue;
    auto sd = [n](double a, double b) {
      return std::sqrt(std::max(0.0, b / n - (a / n) * (a / n)));
    };
    vib[k] = std::max(sd(x1, x2), sd(y1, y2));
    rate_mean[k] = s1 / n;
    rate_sd[k] = sd(s1, s2);
    while (fi < p->fixes.size() && p->fixes[fi].t < tk - o.stops.gps_near_s) ++fi;
    for (size_t j = fi; j < p->fixes.size() && p->fixes[j].t <= tk + o.stops.gps_near_s; ++j) {
      const FixPoint& f = p->fixes[j];
      if (f.excluded || !std::isfinite(f.speed)) continue;
      if (f.speed > o.stops.stationary_gps_speed_m_s) {
        gps_slow[k] = 0;
        break;
      }
      gps_slow[k] = 1;
    }
  }
  return m;
}

// Per knot where no fix is near (gps_slow -1): the speed accel x (less gravity along it)
// integrates to from the last fix with a speed before the gap and, backwards, from the first
// after it; the smaller of the two in magnitude (its drift grows with the distance from the
// fix). 0 elsewhere, and from the drive's ends, where the car stands.
std::vector<double> GapSpeedFromAccel(const Prepared& p, const std::vector<int>& gps_slow) {
  const int K = p.num_knots;
  const double dt = p.dt;
  std::vector<double> out(K, 0.0);
  auto increment = [&p](int k) {  // the speed change over knot interval k, m/s
    return k >= 0 && k + 1 < p.num_knots
               ? p.inc.accel[k].accel_dt_m_s - p.inc.accel[k].gravity_dt_m_s
               : 0.0;
  };
  for (int k = 0; k < K;) {
    if (gps_slow[k] != -1) {
      ++k;
      continue;
    }
    int e = k;
    while (e < K && gps_slow[e] == -1) ++e;
    const double t_start = k * dt, t_end = (e - 1) * dt;
    const FixPoint* before = nullptr;
    const FixPoint* after = nullptr;
    for (const FixPoint& f : p.fixes) {
      if (f.excluded || !std::isfinite(f.speed)) continue;
      if (f.t <= t_start) before = &f;
      if (f.t >= t_end && after == nullptr) after = &f;
    }
    std::vector<double> fwd(e - k, 0.0), bwd(e - k, 0.0);
    double v = before != nullptr ? before->speed : 0.0;
    for (int i = before != nullptr ? static_cast<int>(std::floor(before->t / dt)) : 0; i < k; ++i)
      v += increment(i);
    for (int i = k; i < e; ++i) {
      fwd[i - k] = v;
      v += increment(i);
    }
    v = after != nullptr ? after->speed : 0.0;
    for (int i = after != nullptr ? std::min(K - 1, static_cast<int>(std::ceil(after->t / dt)))
                                  : K - 1;
         i >= e; --i)
      v -= increment(i - 1);
    for (int i = e - 1; i >= k; --i) {
      bwd[i - k] = v;
      v -= increment(i - 1);
    }
    for (int i = k; i < e; ++i) out[i] = std::min(std::abs(fwd[i - k]), std::abs(bwd[i - k]));
    k = e;
  }
  return out;
}

}  // namespace

void FindStops(const SmootherOptions& o, Prepared* p) {
  const int K = p->num_knots;
  const double dt = p->dt;
  p->stationary.assign(K, 0);
  const double half = 0.5 * o.stops.stationary_window_s;
  const Stillness m = MeasureStillness(o, p);
  const std::vector<double>& vib = m.vib;
  const std::vector<double>& rate_mean = m.rate_mean;
  const std::vector<double>& rate_sd = m.rate_sd;
  const std::vector<int>& gps_slow = m.gps_slow;
  std::vector<char> still(K, 0), imu_still(K, 0);
  // Engines and mounts idle differently: where GPS says slow, the IMU thresholds widen to
  // slow_threshold_factor x the median of those knots (a car mostly stands when GPS says slow).
  double vib_thr = o.stops.stationary_accel_std_m_s2, sd_thr = o.stops.stationary_gyro_std_rad_s;
  {
    std::vector<double> v, g;
    for (int k = 0; k < K; ++k)
      if (gps_slow[k] == 1 && std::isfinite(vib[k])) {
        v.push_back(vib[k]);
        g.push_back(rate_sd[k]);
      }
    if (v.size() >= static_cast<size_t>(o.stops.min_slow_knots)) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      std::nth_element(g.begin(), g.begin() + g.size() / 2, g.end());
      vib_thr = std::max(vib_thr, o.stops.slow_threshold_factor * v[v.size() / 2]);
      sd_thr = std::max(sd_thr, o.stops.slow_threshold_factor * g[g.size() / 2]);
    }
  }
  for (int k = 0; k < K; ++k)
    imu_still[k] = std::isfinite(vib[k]) &&
                   std::abs(rate_mean[k]) < o.stops.stationary_gyro_rad_s && rate_sd[k] < sd_thr &&
                   vib[k] < (gps_slow[k] == 1 ? vib_thr : o.stops.stationary_accel_std_m_s2);
  // Smooth cruising can be as quiet as idling: where no fix is near (dropouts, outages) the
  // IMU must be as still as at the stops GPS confirmed (their idle vibration, learned here).
  std::vector<double> idle;
  for (int k = 0; k < K; ++k)
    if (gps_slow[k] == 1 && imu_still[k]) idle.push_back(vib[k]);
  double tight = o.stops.stationary_accel_std_m_s2;
  if (idle.size() >= static_cast<size_t>(o.stops.min_slow_knots)) {
    std::nth_element(idle.begin(), idle.begin() + idle.size() / 2, idle.end());
    tight = std::min(tight, o.stops.idle_vibration_factor * idle[idle.size() / 2]);
  }
  // ...and, on a smooth road, even that can be cruising: there the speed accel x integrates
  // to from the fixes on either side of the gap must have come down to a stop as well.
  const std::vector<double> gap_speed = GapSpeedFromAccel(*p, gps_slow);
  int cruising = 0;
  for (int k = 0; k < K; ++k) {
    const bool quiet = gps_slow[k] == -1 && vib[k] < tight;
    const bool slow = gap_speed[k] < o.stops.stationary_gap_speed_m_s;
    cruising += imu_still[k] && quiet && !slow;
    still[k] = imu_still[k] && (gps_slow[k] == 1 || (quiet && slow));
  }
  if (cruising > 0)
    p->notes.push_back(
        Printf("stationary detection: %d knots without a fix near as still as idling, yet by the "
               "accel's count from the fixes either side moving at %.1f m/s or more: not stops",
               cruising, o.stops.stationary_gap_speed_m_s));
  int n_imu = 0, n_slow = 0;
  for (int k = 0; k < K; ++k) {
    n_imu += imu_still[k];
    n_slow += gps_slow[k] == 1;
  }
  p->notes.push_back("stationary detection: " + std::to_string(n_imu) +
                     " knots still by the IMU, " + std::to_string(n_slow) +
                     " slow by GPS, idle vibration threshold " + std::to_string(tight) +
                     " m/s^2 where no fix is near");
  // Keep only runs of at least min_stationary_s.
  const int min_run = std::max(2, static_cast<int>(std::ceil(o.stops.min_stationary_s / dt)));
  // Trim the ends: a knot within half a window of moving off may already roll.
  const int trim = static_cast<int>(std::ceil(half / dt));
  for (const Run& r : Runs(still)) {
    const int k = static_cast<int>(r.begin), e = static_cast<int>(r.end);
    if (e - k >= min_run)
      for (int i = k + trim; i < e - trim; ++i) p->stationary[i] = 1;
  }
}

double PitchDriftAtStops(const Prepared& p, double min_stop_s) {
  // The IMU's pitch averaged over the first and the last second of each stop.
  auto mean_pitch = [&](double t0, double t1) {
    const auto lo = std::lower_bound(p.imu.begin(), p.imu.end(), t0,
                                     [](const ImuPoint& q, double t) { return q.t < t; });
    double sum = 0;
    int n = 0;
    for (auto it = lo; it != p.imu.end() && it->t <= t1; ++it, ++n) sum += it->imu_pitch;
    return n > 0 ? sum / n : kNaN;
  };
  double sum2 = 0;
  int stops = 0;
  for (const Run& r : Runs(p.stationary)) {
    const double t0 = r.begin * p.dt, t1 = (r.end - 1) * p.dt;
    if (t1 - t0 < min_stop_s) continue;
    const double d = mean_pitch(t1 - 1.0, t1) - mean_pitch(t0, t0 + 1.0);
    if (!std::isfinite(d)) continue;
    sum2 += d * d;
    ++stops;
  }
  return stops > 0 ? std::sqrt(sum2 / stops) : kNaN;
}

}  // namespace smoother
}  // namespace navfuse
