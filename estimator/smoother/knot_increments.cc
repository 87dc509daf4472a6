#include "estimator/smoother/knot_increments.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <utility>

namespace navfuse {
namespace smoother {
namespace {

// a_y, omega w0, omega w1, c0, c1, a_x less gravity (x h)
using LateralSums = std::vector<std::array<double, 6>>;
using RateWeights = std::vector<std::vector<std::pair<size_t, double>>>;

// Sample-and-hold integration, split at knot times: the increments' sums and covered time, and
// the lateral sums still to be divided by the covered time.
void HoldIntegrate(const std::vector<ImuPoint>& imu, int K, double dt, const SmootherOptions& o,
                   KnotIncrements* inc, LateralSums* lat_sum) {
  inc->dpsi.assign(K - 1, 0.0);
  inc->accel.assign(K - 1, AccelIncrement{});
  inc->lateral.assign(K - 1, LateralIncrement{});
  inc->covered_s.assign(K - 1, 0.0);
  lat_sum->assign(K - 1, {0, 0, 0, 0, 0, 0});
  // Each sample stands for the span between the midpoints to its neighbours (holding it from
  // its own time on would delay every increment by half a sample), but for no more than
  // max_sample_hold_s on either side: across an IMU gap, holding the last turn rate for
  // seconds invents a turn; the gap's intervals stay uncovered and are bridged as gaps.
  const size_t n_imu = imu.size();
  const double hold = o.knots.max_sample_hold_s;
  for (size_t i = 0; i < n_imu; ++i) {
    const ImuPoint& q = imu[i];
    double a = i == 0 ? q.t : std::max(0.5 * (imu[i - 1].t + q.t), q.t - hold);
    const double b = i + 1 < n_imu ? std::min(0.5 * (q.t + imu[i + 1].t), q.t + hold) : q.t;
    while (a < b - 1e-12) {
      const int k = std::min(K - 2, static_cast<int>(std::floor(a / dt + 1e-9)));
      const double e = (k == K - 2) ? b : std::min(b, (k + 1) * dt);
      const double h = e - a;
      if (h <= 0) break;
      inc->dpsi[k] += q.yaw_rate * h;
      AccelIncrement& ac = inc->accel[k];
      ac.accel_dt_m_s += q.ax * h;
      ac.accel_y_dt_m_s += q.ay * h;
      ac.omega_sq_dt_rad2_s += q.yaw_rate * q.yaw_rate * h;
      ac.gravity_dt_m_s += q.g_sin_pitch * h;
      ac.dt_s += h;
      const double alpha = std::clamp((0.5 * (a + e) - k * dt) / dt, 0.0, 1.0);
      auto& ls = (*lat_sum)[k];
      ls[0] += q.ay * h;
      ls[1] += q.yaw_rate * (1 - alpha) * h;
      ls[2] += q.yaw_rate * alpha * h;
      ls[3] += (1 - alpha) * h;
      ls[4] += alpha * h;
      ls[5] += (q.ax - q.g_sin_pitch) * h;
      inc->covered_s[k] += h;
      a = e;
    }
  }
}

// The fitted yaw rate at every knot and, with errors in variables, the fit's weights per sample.
void YawRateAtKnots(const std::vector<ImuPoint>& imu, int K, double dt, const SmootherOptions& o,
                    std::vector<double>* rate_at_knot, RateWeights* rate_weights) {
  rate_at_knot->assign(K, 0.0);
  rate_weights->assign(K, {});
  // Yaw rate at the knots for the yaw acceleration: differences of raw 40 Hz samples would be
  // mostly noise, and a moving average biases it (its error w^2/6 omega''' correlates with
  // omega_dot over every turn and shrinks x_c). A local quadratic fit (Savitzky-Golay, on the
  // samples' own times) is exact up to cubic change and averages the noise as well.
  // The fit's value is a weighted sum of the samples; the weights give the noise of the yaw
  // acceleration below (errors in variables, lateral_accel_factor.h).
  {
    const double w = o.knots.yaw_rate_fit_half_window_s;
    size_t lo = 0;
    for (int k = 0; k < K; ++k) {
      const double tk = k * dt;
      while (lo < imu.size() && imu[lo].t < tk - w) ++lo;
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d aty = Eigen::Vector3d::Zero();
      int n = 0;
      size_t hi = lo;
      for (; hi < imu.size() && imu[hi].t <= tk + w; ++hi, ++n) {
        const double x = (imu[hi].t - tk) / w;
        const Eigen::Vector3d row(1.0, x, x * x);
        ata += row * row.transpose();
        aty += row * imu[hi].yaw_rate;
      }
      if (n >= o.knots.yaw_rate_fit_min_samples) {
        const Eigen::Vector3d g = ata.ldlt().solve(Eigen::Vector3d::UnitX());  // (A'A)^-1 e1
        (*rate_at_knot)[k] = g.dot(aty);
        for (size_t i = lo; i < hi && o.knots.yaw_accel_errors_in_variables; ++i) {
          const double x = (imu[i].t - tk) / w;
          (*rate_weights)[k].push_back({i, g[0] + g[1] * x + g[2] * x * x});
        }
      } else if (n > 0) {
        (*rate_at_knot)[k] = aty[0] / n;
        for (size_t i = lo; i < hi && o.knots.yaw_accel_errors_in_variables; ++i)
          (*rate_weights)[k].push_back({i, 1.0 / n});
      } else {
        (*rate_at_knot)[k] = k > 0 ? (*rate_at_knot)[k - 1] : 0.0;
      }
    }
  }
}

// The samples' white noise about every knot (0 where too few samples or not asked for).
void SampleNoiseAtKnots(const std::vector<ImuPoint>& imu, int K, double dt,
                        const SmootherOptions& o, std::vector<double>* rate_noise,
                        std::vector<double>* ay_noise, std::vector<double>* ax_noise) {
  rate_noise->assign(K, 0.0);
  ay_noise->assign(K, 0.0);
  ax_noise->assign(K, 0.0);
  // White noise of the yaw rate samples about the knots: the robust scale (MAD) of second
  // differences over +-yaw_rate_noise_window_s, / sqrt(6) (first differences would count the
  // turn itself: 0.3 rad/s^2 is 0.0075 rad/s per sample, twice the noise). Vibration makes it
  // grow with speed.
  // The same for a_y (the ratio of the two in the lateral factor, yaw_accel_ratio_from_samples)
  // and a_x (its share of the accel-velocity factor's noise, accel_noise_scales_with_s_a).
  if (o.knots.yaw_accel_errors_in_variables || o.knots.accel_noise_scales_with_s_a) {
    const size_t m = imu.size();
    std::vector<double> diff(m > 2 ? m - 2 : 0), diff_ay(diff.size()),
        diff_ax(diff.size());  // [i]: about sample i + 1
    for (size_t i = 0; i + 2 < m; ++i) {
      diff[i] = imu[i + 2].yaw_rate - 2 * imu[i + 1].yaw_rate + imu[i].yaw_rate;
      diff_ay[i] = imu[i + 2].ay - 2 * imu[i + 1].ay + imu[i].ay;
      diff_ax[i] = imu[i + 2].ax - 2 * imu[i + 1].ax + imu[i].ax;
    }
    const double half = o.knots.yaw_rate_noise_window_s;
    size_t lo = 0, hi = 0;
    std::vector<double> a;
    auto robust_sd = [&a](const std::vector<double>& d, size_t from, size_t to) {
      a.clear();
      for (size_t i = from; i < to; ++i) a.push_back(std::abs(d[i]));
      std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
      return 1.4826 * a[a.size() / 2] / std::sqrt(6.0);
    };
    for (int k = 0; k < K; ++k) {
      const double tk = k * dt;
      while (lo < diff.size() && imu[lo].t < tk - half) ++lo;
      hi = std::max(hi, lo);
      while (hi < diff.size() && imu[hi + 2].t <= tk + half) ++hi;
      if (hi - lo < static_cast<size_t>(o.knots.sample_noise_min_differences)) continue;
      (*rate_noise)[k] = robust_sd(diff, lo, hi);
      if (o.knots.yaw_accel_ratio_from_samples) (*ay_noise)[k] = robust_sd(diff_ay, lo, hi);
      if (o.knots.accel_noise_scales_with_s_a) (*ax_noise)[k] = robust_sd(diff_ax, lo, hi);
    }
  }
}

}  // namespace

KnotIncrements IntegrateKnotIncrements(const std::vector<ImuPoint>& imu, int K, double dt,
                                       const SmootherOptions& o) {
  KnotIncrements result;
  KnotIncrements* inc = &result;
  LateralSums lat_sum;
  HoldIntegrate(imu, K, dt, o, inc, &lat_sum);
  std::vector<double> rate_at_knot;
  RateWeights rate_weights;
  YawRateAtKnots(imu, K, dt, o, &rate_at_knot, &rate_weights);
  std::vector<double> rate_noise, ay_noise, ax_noise;
  SampleNoiseAtKnots(imu, K, dt, o, &rate_noise, &ay_noise, &ax_noise);
  // Samples per knot interval (the a_y mean's variance is the samples' over their count).
  std::vector<int> samples_in(K - 1, 0);
  for (const ImuPoint& q : imu) {
    const int k = static_cast<int>(std::floor(q.t / dt));
    if (k >= 0 && k < K - 1) ++samples_in[k];
  }
  inc->accel_sigma_floor.assign(K - 1, 0.0);
  inc->lateral_sigma_floor.assign(K - 1, 0.0);
  for (int k = 0; k + 1 < K; ++k) {
    const double c = inc->covered_s[k];
    if (o.knots.sample_noise_floors_sigma) {
      // The increments' sigma from the samples alone: A's sd c / sqrt(n), a_y mean's sd / sqrt(n).
      const double n = std::max(1, samples_in[k]);
      inc->accel_sigma_floor[k] = 0.5 * (ax_noise[k] + ax_noise[k + 1]) * c / std::sqrt(n);
      inc->lateral_sigma_floor[k] = 0.5 * (ay_noise[k] + ay_noise[k + 1]) / std::sqrt(n);
    }
    // A = sum a_x h over n samples of about c / n each: its noise variance sd^2 c^2 / n, as a
    // share of the factor's sigma^2 = accel_noise^2 c. Not where the sigma is floored at the
    // samples' scatter: a sparse IMU's second differences hold the car's manoeuvres too, and
    // taken as A's noise they over-correct s_a (3.5-6% high at 1 Hz on the recordings).
    const double ax = 0.5 * (ax_noise[k] + ax_noise[k + 1]);
    if (ax > 0 && samples_in[k] > 0 && c > 0 && !o.knots.sample_noise_floors_sigma)
      inc->accel[k].accel_noise_fraction = std::min(
          1.0, ax * ax * c /
                   (samples_in[k] * o.noise.accel_noise_m_s_rts * o.noise.accel_noise_m_s_rts));
    LateralIncrement& l = inc->lateral[k];
    if (c > 0) {
      l.accel_y_mean_m_s2 = lat_sum[k][0] / c;
      l.omega_w0_rad_s = lat_sum[k][1] / c;
      l.omega_w1_rad_s = lat_sum[k][2] / c;
      l.weight_c0 = lat_sum[k][3] / c;
      l.weight_c1 = lat_sum[k][4] / c;
      l.accel_x_mean_m_s2 = lat_sum[k][5] / c;
    }
    l.omega_dot_mean_rad_s2 = (rate_at_knot[k + 1] - rate_at_knot[k]) / dt;
    // Its noise: sum over the samples of (weight at k+1 - weight at k)^2, times the samples'
    // noise variance, / dt^2 (the windows overlap: merged by sample index).
    if (o.knots.yaw_accel_errors_in_variables) {
      const auto& a = rate_weights[k];
      const auto& b = rate_weights[k + 1];
      double sum = 0;
      size_t i = 0, j = 0;
      while (i < a.size() || j < b.size()) {
        if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
          sum += a[i].second * a[i].second;
          ++i;
        } else if (i == a.size() || b[j].first < a[i].first) {
          sum += b[j].second * b[j].second;
          ++j;
        } else {
          const double d = b[j].second - a[i].second;
          sum += d * d;
          ++i;
          ++j;
        }
      }
      const double noise = 0.5 * (rate_noise[k] + rate_noise[k + 1]);
      l.omega_dot_variance_rad2_s4 = noise * noise * sum / (dt * dt);
      const double ay = 0.5 * (ay_noise[k] + ay_noise[k + 1]);
      if (ay > 0 && samples_in[k] > 0) l.accel_y_mean_variance_m2_s4 = ay * ay / samples_in[k];
    }
  }
  return result;
}

bool SameSamples(const std::vector<ImuPoint>& a, const std::vector<ImuPoint>& b) {
  if (a.size() != b.size()) return false;
  const auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  for (size_t i = 0; i < a.size(); ++i) {
    const ImuPoint &p = a[i], &q = b[i];
    const bool equal = same(p.t, q.t) && same(p.yaw_rate, q.yaw_rate) && same(p.ax, q.ax) &&
                       same(p.ay, q.ay) && same(p.g_sin_pitch, q.g_sin_pitch) &&
                       same(p.roll, q.roll) && same(p.pitch, q.pitch) &&
                       same(p.pitch_rate, q.pitch_rate) && same(p.imu_pitch, q.imu_pitch) &&
                       same(p.mag.x(), q.mag.x()) && same(p.mag.y(), q.mag.y()) &&
                       same(p.mag.z(), q.mag.z()) && p.mag_ok == q.mag_ok;
    if (!equal) return false;
  }
  return true;
}

double YawIntegralError(const std::vector<ImuPoint>& imu, double max_step_s) {
  double fine = 0, coarse = 0;
  for (size_t i = 0; i + 2 < imu.size(); i += 2) {
    const ImuPoint &a = imu[i], &b = imu[i + 1], &c = imu[i + 2];
    if (b.t - a.t > max_step_s || c.t - b.t > max_step_s) continue;
    fine += 0.5 * (a.yaw_rate + b.yaw_rate) * (b.t - a.t) +
            0.5 * (b.yaw_rate + c.yaw_rate) * (c.t - b.t);
    coarse += 0.5 * (a.yaw_rate + c.yaw_rate) * (c.t - a.t);
  }
  return (coarse - fine) / 3.0;
}

}  // namespace smoother
}  // namespace navfuse
