#include "estimator/smoother/stops.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "drivers/format.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace smoother {
namespace {

// Per knot, over the stationary window: the IMU's vibration (larger std of a_x, a_y), the yaw
// rate's mean and std, and what a fix near says (1 slow, 0 moving, -1 none near); over the
// rotation window, the std of the yaw and pitch rates' means per knot interval (NaN without a
// gyro y): the car's slow rotation, which the engine's vibration averages out of.
struct Stillness {
  std::vector<double> vib, rate_mean, rate_sd, turn_lf, pitch_lf;
  std::vector<int> gps_slow;
  int samples_per_knot = 0;  // the median over knots with samples
};

// m->turn_lf and m->pitch_lf: per knot, the std over rotation_window_s of the yaw and pitch
// rates averaged over each knot's interval (samples within dt / 2 of the knot).
void MeasureSlowRotation(const SmootherOptions& o, const Prepared& p, Stillness* m) {
  const int K = p.num_knots;
  std::vector<double> yaw(K, 0.0), pitch(K, 0.0), yaw_mean(K, kNaN), pitch_mean(K, kNaN);
  std::vector<int> n(K, 0), n_pitch(K, 0);
  for (const ImuPoint& q : p.imu) {
    const long k = std::lround(q.t / p.dt);
    if (k < 0 || k >= K) continue;
    yaw[k] += q.yaw_rate;
    ++n[k];
    if (!std::isfinite(q.pitch_rate)) continue;
    pitch[k] += q.pitch_rate;
    ++n_pitch[k];
  }
  for (int k = 0; k < K; ++k) {
    if (n[k] > 0) yaw_mean[k] = yaw[k] / n[k];
    if (n_pitch[k] > 0) pitch_mean[k] = pitch[k] / n_pitch[k];
  }
  std::vector<double> counts;
  for (int c : n)
    if (c > 0) counts.push_back(c);
  m->samples_per_knot = counts.empty() ? 0 : static_cast<int>(Median(std::move(counts)));
  m->turn_lf.assign(K, kNaN);
  m->pitch_lf.assign(K, kNaN);
  const int h = std::max(1, static_cast<int>(std::lround(0.5 * o.stops.rotation_window_s / p.dt)));
  auto sd = [&](const std::vector<double>& v, int k) {
    double s1 = 0, s2 = 0;
    int c = 0;
    for (int i = std::max(0, k - h); i <= std::min(K - 1, k + h); ++i) {
      if (!std::isfinite(v[i])) continue;
      s1 += v[i];
      s2 += v[i] * v[i];
      ++c;
    }
    return c > h ? std::sqrt(std::max(0.0, s2 / c - (s1 / c) * (s1 / c))) : kNaN;
  };
  for (int k = 0; k < K; ++k) {
    m->turn_lf[k] = sd(yaw_mean, k);
    m->pitch_lf[k] = sd(pitch_mean, k);
  }
}

// Whether the knots' means hold samples enough to average the engine's vibration out, so that
// the slow rotation may widen the vibration's limit (stops.rotation_min_samples_per_knot).
bool MeansLoseTheVibration(const SmootherOptions& o, const Stillness& m) {
  return m.samples_per_knot >= o.stops.rotation_min_samples_per_knot;
}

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
  MeasureSlowRotation(o, *p, &m);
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

// The IMU's limits for a still knot, learnt from the drive where fixes say slow.
struct StillLimits {
  double vib_slow = 0, sd = 0;  // vibration where a fix near says slow; yaw rate std, m/s^2, rad/s
  double vib_gap = 0;           // vibration where no fix is near, m/s^2
  // Slow yaw and pitch rotation where no fix is near, rad/s (infinite: not learnt).
  double turn_gap = std::numeric_limits<double>::infinity();
  double pitch_gap = std::numeric_limits<double>::infinity();
};

// The median of v over the knots where use is set and v is finite; NaN with fewer than n.
double MedianWhere(const std::vector<double>& v, const std::vector<char>& use, int n) {
  std::vector<double> x;
  for (size_t k = 0; k < v.size(); ++k)
    if (use[k] && std::isfinite(v[k])) x.push_back(v[k]);
  return x.size() >= static_cast<size_t>(n) ? Median(std::move(x)) : kNaN;
}

// Engines and mounts idle differently: where GPS says slow, the IMU thresholds widen to
// slow_threshold_factor x the median of those knots (a car mostly stands when GPS says slow).
// Where no fix is near (dropouts, outages) smooth cruising can be as quiet as idling, so the
// IMU must be as still as at the stops GPS confirmed: their vibration and, since an engine's
// idle can shake as hard as the road, their slow rotation (the car turns and pitches on the
// road, not at a stand).
StillLimits LearnStillLimits(const SmootherOptions& o, const Stillness& m,
                             std::vector<char>* confirmed) {
  const SmootherStopOptions& so = o.stops;
  const int K = static_cast<int>(m.vib.size());
  StillLimits l;
  l.vib_slow = so.stationary_accel_std_m_s2;
  l.sd = so.stationary_gyro_std_rad_s;
  std::vector<char> slow(K);
  for (int k = 0; k < K; ++k) slow[k] = m.gps_slow[k] == 1;
  const double vib_slow = MedianWhere(m.vib, slow, so.min_slow_knots);
  if (std::isfinite(vib_slow)) {
    l.vib_slow = std::max(l.vib_slow, so.slow_threshold_factor * vib_slow);
    l.sd = std::max(l.sd, so.slow_threshold_factor * MedianWhere(m.rate_sd, slow, 0));
  }
  confirmed->assign(K, 0);
  for (int k = 0; k < K; ++k)
    (*confirmed)[k] = slow[k] && std::isfinite(m.vib[k]) &&
                      std::abs(m.rate_mean[k]) < so.stationary_gyro_rad_s && m.rate_sd[k] < l.sd &&
                      m.vib[k] < l.vib_slow;
  const double idle = MedianWhere(m.vib, *confirmed, so.min_slow_knots);
  const double turn = MedianWhere(m.turn_lf, *confirmed, so.min_slow_knots);
  const double pitch = MedianWhere(m.pitch_lf, *confirmed, so.min_slow_knots);
  l.vib_gap = so.stationary_accel_std_m_s2;
  if (!std::isfinite(idle)) return l;
  l.vib_gap = std::min(l.vib_gap, so.idle_vibration_factor * idle);
  if (so.rotation_factor > 0 && std::isfinite(turn)) {
    l.turn_gap = so.rotation_factor * turn;
    if (std::isfinite(pitch)) l.pitch_gap = so.rotation_factor * pitch;
    // Where each knot's mean averages the engine's vibration out, the rotation tells cruising
    // from idling: the vibration need only be the stops'.
    if (MeansLoseTheVibration(o, m)) l.vib_gap = so.idle_vibration_factor * idle;
  }
  return l;
}

}  // namespace

void FindStops(const SmootherOptions& o, Prepared* p) {
  const int K = p->num_knots;
  const double dt = p->dt;
  p->stationary.assign(K, 0);
  const Stillness m = MeasureStillness(o, p);
  std::vector<char> confirmed;
  const StillLimits l = LearnStillLimits(o, m, &confirmed);
  // ...and, on a smooth road, even that can be cruising: there the speed accel x integrates
  // to from the fixes on either side of the gap must have come down to a stop as well.
  const std::vector<double> gap_speed = GapSpeedFromAccel(*p, m.gps_slow);
  auto below = [](double x, double limit) { return !std::isfinite(x) || x < limit; };
  std::vector<char> still(K, 0);
  int cruising = 0, n_imu = 0, n_slow = 0;
  for (int k = 0; k < K; ++k) {
    const bool core = std::isfinite(m.vib[k]) &&
                      std::abs(m.rate_mean[k]) < o.stops.stationary_gyro_rad_s &&
                      m.rate_sd[k] < l.sd;
    n_imu +=
        core && m.vib[k] < (m.gps_slow[k] == 1 ? l.vib_slow : o.stops.stationary_accel_std_m_s2);
    n_slow += m.gps_slow[k] == 1;
    const bool quiet = m.gps_slow[k] == -1 && core && m.vib[k] < l.vib_gap &&
                       below(m.turn_lf[k], l.turn_gap) && below(m.pitch_lf[k], l.pitch_gap);
    const bool slow = gap_speed[k] < o.stops.stationary_gap_speed_m_s;
    cruising += quiet && !slow;
    still[k] = confirmed[k] || (quiet && slow);
  }
  if (o.stops.rotation_factor > 0 && !MeansLoseTheVibration(o, m))
    p->notes.push_back(Printf(
        "stationary detection: %d IMU samples a knot interval, fewer than %d: their means keep "
        "the engine's vibration, so where no fix is near the slow rotation does not widen the "
        "vibration's limit",
        m.samples_per_knot, o.stops.rotation_min_samples_per_knot));
  if (cruising > 0)
    p->notes.push_back(
        Printf("stationary detection: %d knots without a fix near as still as idling, yet by the "
               "accel's count from the fixes either side moving at %.1f m/s or more: not stops",
               cruising, o.stops.stationary_gap_speed_m_s));
  p->notes.push_back(Printf(
      "stationary detection: %d knots still by the IMU, %d slow by GPS; where no fix is near, "
      "vibration below %.3f m/s^2 and slow yaw and pitch rotation below %.5f and %.5f rad/s",
      n_imu, n_slow, l.vib_gap, l.turn_gap, l.pitch_gap));
  // Keep only runs of at least min_stationary_s.
  const int min_run = std::max(2, static_cast<int>(std::ceil(o.stops.min_stationary_s / dt)));
  // Trim the ends: a knot within half a window of moving off may already roll.
  const int trim = static_cast<int>(std::ceil(0.5 * o.stops.stationary_window_s / dt));
  for (const Run& r : Runs(still)) {
    const int k = static_cast<int>(r.begin), e = static_cast<int>(r.end);
    if (e - k >= min_run)
      for (int i = k + trim; i < e - trim; ++i) p->stationary[i] = 1;
  }
}

double PitchDriftAtStops(const Prepared& p, double min_stop_s, int* counted) {
  // The pitch gravity is taken out of accel x with (the gyro's where it is used), averaged over
  // the first and the last second of each stop.
  auto mean_pitch = [&](double t0, double t1) {
    const auto lo = std::lower_bound(p.imu.begin(), p.imu.end(), t0,
                                     [](const ImuPoint& q, double t) { return q.t < t; });
    double sum = 0;
    int n = 0;
    for (auto it = lo; it != p.imu.end() && it->t <= t1; ++it, ++n)
      sum += std::asin(std::clamp(it->g_sin_pitch / kGravity, -1.0, 1.0));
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
  if (counted != nullptr) *counted = stops;
  return stops > 0 ? std::sqrt(sum2 / stops) : kNaN;
}

}  // namespace smoother
}  // namespace navfuse
