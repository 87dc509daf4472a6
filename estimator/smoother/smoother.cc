#include "estimator/smoother/smoother.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>

#include "drivers/format.h"
#include "estimator/common/attitude.h"
#include "factors/accel_velocity_factor.h"
#include "factors/bias_random_walk_factor.h"
#include "factors/gps_position_factor.h"
#include "factors/gps_velocity_factor.h"
#include "factors/gps_wander_factor.h"
#include "factors/gyro_integration_factor.h"
#include "factors/kinematics_factor.h"
#include "factors/lateral_accel_factor.h"
#include "factors/magnetometer_factor.h"
#include "factors/prior_factor.h"
#include "factors/stationary_heading_factor.h"
#include "factors/zero_velocity_factor.h"

namespace navfuse {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

double Wrap(double a) { return std::remainder(a, 2.0 * kPi); }

struct ImuPoint {
  double t = 0;            // s since the first IMU sample
  double yaw_rate = 0;     // rad/s
  double ax = 0, ay = 0;   // m/s^2 (ay with gravity from roll removed when attitude is used)
  double g_sin_pitch = 0;  // m/s^2
  double roll = 0, pitch = 0;
  double pitch_rate = kNaN;  // Euler pitch rate from the gyro, rad/s (NaN: no gyro y)
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();
  bool mag_ok = false;
};

struct FixPoint {
  double t = 0;  // receive time, s since the first IMU sample
  double unix_s = 0;
  Eigen::Vector2d en = Eigen::Vector2d::Zero();
  double sigma_m = 0;
  double speed = kNaN, course = kNaN;
  double hdop = kNaN;
  bool receiver_velocity = false;  // speed and course from the receiver, not differenced
  bool excluded = false;
};

// Everything computed once from the drive: preintegrated increments, knot samples, flags.
struct Prepared {
  double t0_unix = 0;
  double dt = 0.2;
  int num_knots = 0;
  double bias_dt = 2.0;
  int num_bias = 0;
  LocalFrame frame{0.0, 0.0};
  std::vector<ImuPoint> imu;
  std::vector<FixPoint> fixes;
  // Per interval k (knot k to k+1).
  std::vector<double> dpsi;
  std::vector<AccelIncrement> accel;
  std::vector<LateralIncrement> lateral;
  std::vector<double> covered_s;
  std::vector<int> bias_index;
  // Per knot.
  std::vector<MagnetometerSample> mag;
  std::vector<char> mag_measured;  // the knot has magnetometer samples
  std::vector<char> mag_ok;        // ...and its factor is used (not a transient)
  std::vector<char> stationary;
  double inclination_deg = 66.0;
  double mean_roll = 0, mean_pitch = 0;
  TiltCorrection tilt;  // the IMU's roll/pitch against the gyro's (level_from_gyro)
  std::vector<std::string> notes;
};

// The values of every parameter block.
struct State {
  std::vector<double> heading, speed, gyro_bias, accel_bias;
  std::vector<std::array<double, 2>> position;
  std::vector<std::array<double, 2>> wander;  // GPS wander knots
  std::array<double, 3> hard_iron{0, 0, 0};
  std::array<double, 3> soft_h{1, 0, 1};  // s_xx, s_xy, s_yy
  std::array<double, 3> soft_v{0, 0, 1};  // s_xz, s_yz, s_zz
  double heading_offset = 0, velocity_scale = 1, x_c = 1, time_offset = 0, lateral_bias = 0;
  double accel_x_arm = 1;  // accel x's centripetal arm (accel_x_arm_is_x_c false), m
  double antenna_x = 0;    // GPS antenna ahead of the rear axle, m
};

// The block accel x's centripetal term uses: x_c, or its own arm (accel_x_arm_is_x_c false).
double* AccelXArm(State* s, bool is_x_c) { return is_x_c ? &s->x_c : &s->accel_x_arm; }
const double* AccelXArm(const State& s, bool is_x_c) { return is_x_c ? &s.x_c : &s.accel_x_arm; }

bool InAny(double t, const std::vector<std::pair<double, double>>& spans) {
  for (const auto& s : spans)
    if (t >= s.first && t <= s.second) return true;
  return false;
}

double InterpLinear(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty()) return kNaN;
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const size_t i = std::upper_bound(t.begin(), t.end(), x) - t.begin() - 1;
  const double f = (x - t[i]) / (t[i + 1] - t[i]);
  return v[i] + f * (v[i + 1] - v[i]);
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
    return k >= 0 && k + 1 < p.num_knots ? p.accel[k].accel_dt_m_s - p.accel[k].gravity_dt_m_s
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

// The pitch from the gyro (SmootherOptions::gyro_pitch_tau_s), for gravity in accel x and for
// levelling the magnetometer: theta = theta_g + LP(theta_imu - theta_g), theta_g the Euler pitch
// rate integrated, LP a first-order low pass run forwards and then backwards (zero phase, so a
// constant gyro bias, a ramp in theta_g, passes through unchanged). Across a gap longer than
// max_gap_s theta_g is held; the IMU's pitch then carries the change, over tau.
void GyroAidedPitch(double tau_s, double max_gap_s, std::vector<ImuPoint>* imu) {
  std::vector<ImuPoint>& v = *imu;
  const size_t n = v.size();
  std::vector<double> gyro(n, 0.0), low(n);
  for (size_t i = 1; i < n; ++i) {
    const double dt = v[i].t - v[i - 1].t;
    const double r0 = v[i - 1].pitch_rate, r1 = v[i].pitch_rate;
    const bool step = std::isfinite(r0) && std::isfinite(r1) && dt <= max_gap_s;
    gyro[i] = gyro[i - 1] + (step ? 0.5 * (r0 + r1) * dt : 0.0);
  }
  auto imu_pitch = [&](size_t i) {
    return std::asin(std::clamp(v[i].g_sin_pitch / kGravity, -1.0, 1.0));
  };
  low[0] = imu_pitch(0) - gyro[0];
  for (size_t i = 1; i < n; ++i) {
    const double a = std::exp(-(v[i].t - v[i - 1].t) / tau_s);
    low[i] = a * low[i - 1] + (1.0 - a) * (imu_pitch(i) - gyro[i]);
  }
  for (size_t i = n - 1; i-- > 0;) {
    const double a = std::exp(-(v[i + 1].t - v[i].t) / tau_s);
    low[i] = a * low[i + 1] + (1.0 - a) * low[i];
  }
  for (size_t i = 0; i < n; ++i) {
    const double pitch = gyro[i] + low[i];
    v[i].pitch += pitch - imu_pitch(i);  // the levelling pitch, shifted as the IMU's was
    v[i].g_sin_pitch = kGravity * std::sin(pitch);
  }
}

Status Prepare(const Drive& drive, const SmootherOptions& o, Prepared* p) {
  // --- IMU
  TiltCorrection& tilt = p->tilt;
  if (o.level_from_gyro) {
    tilt = EstimateTiltCorrection(drive.imu);
    p->notes.push_back(tilt.note);
  }
  for (const ImuSample& s : drive.imu) {
    if (!std::isfinite(s.t_s) || !std::isfinite(s.gyro_rad_s.z()) ||
        !std::isfinite(s.accel_m_s2.x()) || !std::isfinite(s.accel_m_s2.y()))
      continue;
    ImuPoint q;
    double roll = 0, pitch = 0;  // the IMU's own: for gravity
    SampleTilt(s, &roll, &pitch);
    if (!std::isfinite(roll)) roll = 0;
    if (!std::isfinite(pitch)) pitch = 0;
    // Shifted to the gyro's: for levelling the magnetometer and for the Euler yaw rate.
    q.roll = roll + (tilt.applied ? tilt.roll_rad : 0.0);
    q.pitch = pitch + (tilt.applied ? tilt.pitch_rad : 0.0);
    q.t = s.t_s;
    q.yaw_rate = s.gyro_rad_s.z();
    q.ax = s.accel_m_s2.x();
    q.ay = s.accel_m_s2.y();
    if (o.use_imu_attitude) {
      // Euler yaw rate (ZYX): psi_dot = (q sin(roll) + r cos(roll)) / cos(pitch).
      if (std::isfinite(s.gyro_rad_s.y()))
        q.yaw_rate = (s.gyro_rad_s.y() * std::sin(q.roll) + s.gyro_rad_s.z() * std::cos(q.roll)) /
                     std::cos(q.pitch);
      q.g_sin_pitch = kGravity * std::sin(pitch);
      // Euler pitch rate (ZYX): theta_dot = q cos(roll) - r sin(roll).
      if (std::isfinite(s.gyro_rad_s.y()))
        q.pitch_rate = s.gyro_rad_s.y() * std::cos(q.roll) - s.gyro_rad_s.z() * std::sin(q.roll);
      q.ay += kGravity * std::sin(roll) * std::cos(pitch);
    }
    q.mag_ok = s.mag_gauss.allFinite();
    if (q.mag_ok) q.mag = s.mag_gauss;
    if (!p->imu.empty() && q.t <= p->imu.back().t) continue;  // time must increase
    p->imu.push_back(q);
  }
  if (p->imu.size() < 100) return Status::Error("smoother: fewer than 100 usable IMU samples");
  if (o.use_imu_attitude && o.gyro_pitch_tau_s > 0)
    GyroAidedPitch(o.gyro_pitch_tau_s, 2.0 * o.max_sample_hold_s, &p->imu);
  p->t0_unix = p->imu.front().t;
  for (ImuPoint& q : p->imu) q.t -= p->t0_unix;
  const double t_end = p->imu.back().t;
  p->dt = o.knot_interval_s;
  p->num_knots = static_cast<int>(std::floor(t_end / p->dt)) + 1;
  if (p->num_knots < 3) return Status::Error("smoother: drive shorter than three knots");
  const int K = p->num_knots;
  const double dt = p->dt;

  // --- GPS
  const GpsFix* first = nullptr;
  for (const GpsFix& f : drive.gps)
    if (std::isfinite(f.lat_deg) && std::isfinite(f.lon_deg) && std::isfinite(f.t_s)) {
      first = &f;
      break;
    }
  if (!first) return Status::Error("smoother: the drive has no GPS fix");
  p->frame = LocalFrame(first->lat_deg, first->lon_deg, 0.0);
  p->inclination_deg = DipoleInclinationDeg(first->lat_deg, first->lon_deg);
  for (const GpsFix& f : drive.gps) {
    if (!std::isfinite(f.lat_deg) || !std::isfinite(f.lon_deg) || !std::isfinite(f.t_s)) continue;
    FixPoint x;
    x.unix_s = f.t_s;
    x.t = f.t_s - p->t0_unix;
    if (x.t < 0 || x.t > t_end) continue;
    if (!p->fixes.empty() && x.t <= p->fixes.back().t) continue;
    x.en = p->frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
    const double hdop = std::isfinite(f.hdop) && f.hdop > 0 ? f.hdop : o.gps_default_hdop;
    x.sigma_m = o.gps_white_sigma_m * hdop;
    x.hdop = hdop;
    x.excluded = InAny(f.t_s, o.gps_excluded_s);
    if (f.has_speed()) x.speed = f.speed_m_s;
    if (f.has_course()) x.course = f.course_deg * kDeg;
    x.receiver_velocity = f.has_speed() && f.has_course();
    p->fixes.push_back(x);
  }
  // Differenced speed and course where the receiver gave none (central, across short gaps).
  {
    std::vector<size_t> used;
    for (size_t i = 0; i < p->fixes.size(); ++i)
      if (!p->fixes[i].excluded) used.push_back(i);
    for (size_t u = 0; u < used.size(); ++u) {
      FixPoint& x = p->fixes[used[u]];
      if (std::isfinite(x.speed) && std::isfinite(x.course)) continue;
      const FixPoint& a = p->fixes[used[u > 0 ? u - 1 : u]];
      const FixPoint& b = p->fixes[used[u + 1 < used.size() ? u + 1 : u]];
      const double span = b.t - a.t;
      if (span <= 0 || span > 2.5) continue;
      const Eigen::Vector2d d = b.en - a.en;
      if (!std::isfinite(x.speed)) x.speed = d.norm() / span;
      if (!std::isfinite(x.course) && d.norm() / span > 1.0) x.course = std::atan2(d.x(), d.y());
    }
  }

  // A recording whose longitudes lost their sign is a mirror image: GPS turns left where the
  // gyro turns right. Compare course changes with the gyro and flip the longitudes if so.
  {
    double sxy = 0, sxx = 0, syy = 0;
    size_t ii = 0;
    for (size_t j = 0; j + 1 < p->fixes.size(); ++j) {
      const FixPoint& a = p->fixes[j];
      const FixPoint& b = p->fixes[j + 1];
      if (!(a.speed > 3 && b.speed > 3) || !std::isfinite(a.course) || !std::isfinite(b.course) ||
          b.t - a.t > 1.5)
        continue;
      const double course_rate = Wrap(b.course - a.course) / (b.t - a.t);
      double gyro = 0;
      int n = 0;
      while (ii < p->imu.size() && p->imu[ii].t < a.t) ++ii;
      for (size_t i = ii; i < p->imu.size() && p->imu[i].t < b.t; ++i, ++n)
        gyro += p->imu[i].yaw_rate;
      if (n == 0) continue;
      gyro /= n;
      sxy += course_rate * gyro;
      sxx += course_rate * course_rate;
      syy += gyro * gyro;
    }
    const double corr = sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
    if (corr < -0.5) {
      p->notes.push_back("GPS track is the mirror image of the gyro's turns (correlation " +
                         std::to_string(corr) + "): longitudes taken with the opposite sign");
      return Status::Error("mirrored");
    }
  }

  // --- intervals: integrate the IMU between knots (sample-and-hold, split at knot times)
  p->dpsi.assign(K - 1, 0.0);
  p->accel.assign(K - 1, AccelIncrement{});
  p->lateral.assign(K - 1, LateralIncrement{});
  p->covered_s.assign(K - 1, 0.0);
  std::vector<std::array<double, 5>> lat_sum(K - 1, {0, 0, 0, 0, 0});
  // Each sample stands for the span between the midpoints to its neighbours (holding it from
  // its own time on would delay every increment by half a sample), but for no more than
  // max_sample_hold_s on either side: across an IMU gap, holding the last turn rate for
  // seconds invents a turn; the gap's intervals stay uncovered and are bridged as gaps.
  const size_t n_imu = p->imu.size();
  const double hold = o.max_sample_hold_s;
  for (size_t i = 0; i < n_imu; ++i) {
    const ImuPoint& q = p->imu[i];
    double a = i == 0 ? q.t : std::max(0.5 * (p->imu[i - 1].t + q.t), q.t - hold);
    const double b = i + 1 < n_imu ? std::min(0.5 * (q.t + p->imu[i + 1].t), q.t + hold) : q.t;
    while (a < b - 1e-12) {
      const int k = std::min(K - 2, static_cast<int>(std::floor(a / dt + 1e-9)));
      const double e = (k == K - 2) ? b : std::min(b, (k + 1) * dt);
      const double h = e - a;
      if (h <= 0) break;
      p->dpsi[k] += q.yaw_rate * h;
      AccelIncrement& ac = p->accel[k];
      ac.accel_dt_m_s += q.ax * h;
      ac.omega_sq_dt_rad2_s += q.yaw_rate * q.yaw_rate * h;
      ac.gravity_dt_m_s += q.g_sin_pitch * h;
      ac.dt_s += h;
      const double alpha = std::clamp((0.5 * (a + e) - k * dt) / dt, 0.0, 1.0);
      auto& ls = lat_sum[k];
      ls[0] += q.ay * h;
      ls[1] += q.yaw_rate * (1 - alpha) * h;
      ls[2] += q.yaw_rate * alpha * h;
      ls[3] += (1 - alpha) * h;
      ls[4] += alpha * h;
      p->covered_s[k] += h;
      a = e;
    }
  }
  // Yaw rate at the knots for the yaw acceleration: differences of raw 40 Hz samples would be
  // mostly noise, and a moving average biases it (its error w^2/6 omega''' correlates with
  // omega_dot over every turn and shrinks x_c). A local quadratic fit (Savitzky-Golay, on the
  // samples' own times) is exact up to cubic change and averages the noise as well.
  // The fit's value is a weighted sum of the samples; the weights give the noise of the yaw
  // acceleration below (errors in variables, lateral_accel_factor.h).
  std::vector<double> rate_at_knot(K, 0.0);
  std::vector<std::vector<std::pair<size_t, double>>> rate_weights(K);
  {
    const double w = o.yaw_rate_fit_half_window_s;
    size_t lo = 0;
    for (int k = 0; k < K; ++k) {
      const double tk = k * dt;
      while (lo < p->imu.size() && p->imu[lo].t < tk - w) ++lo;
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d aty = Eigen::Vector3d::Zero();
      int n = 0;
      size_t hi = lo;
      for (; hi < p->imu.size() && p->imu[hi].t <= tk + w; ++hi, ++n) {
        const double x = (p->imu[hi].t - tk) / w;
        const Eigen::Vector3d row(1.0, x, x * x);
        ata += row * row.transpose();
        aty += row * p->imu[hi].yaw_rate;
      }
      if (n >= 5) {
        const Eigen::Vector3d g = ata.ldlt().solve(Eigen::Vector3d::UnitX());  // (A'A)^-1 e1
        rate_at_knot[k] = g.dot(aty);
        for (size_t i = lo; i < hi && o.yaw_accel_errors_in_variables; ++i) {
          const double x = (p->imu[i].t - tk) / w;
          rate_weights[k].push_back({i, g[0] + g[1] * x + g[2] * x * x});
        }
      } else if (n > 0) {
        rate_at_knot[k] = aty[0] / n;
        for (size_t i = lo; i < hi && o.yaw_accel_errors_in_variables; ++i)
          rate_weights[k].push_back({i, 1.0 / n});
      } else {
        rate_at_knot[k] = k > 0 ? rate_at_knot[k - 1] : 0.0;
      }
    }
  }
  // White noise of the yaw rate samples about the knots: the robust scale (MAD) of second
  // differences over +-yaw_rate_noise_window_s, / sqrt(6) (first differences would count the
  // turn itself: 0.3 rad/s^2 is 0.0075 rad/s per sample, twice the noise). Vibration makes it
  // grow with speed.
  // The same for a_y (the ratio of the two in the lateral factor, yaw_accel_ratio_from_samples)
  // and a_x (its share of the accel-velocity factor's noise, accel_noise_scales_with_s_a).
  std::vector<double> rate_noise(K, 0.0), ay_noise(K, 0.0), ax_noise(K, 0.0);
  if (o.yaw_accel_errors_in_variables || o.accel_noise_scales_with_s_a) {
    const size_t m = p->imu.size();
    std::vector<double> diff(m > 2 ? m - 2 : 0), diff_ay(diff.size()),
        diff_ax(diff.size());  // [i]: about sample i + 1
    for (size_t i = 0; i + 2 < m; ++i) {
      diff[i] = p->imu[i + 2].yaw_rate - 2 * p->imu[i + 1].yaw_rate + p->imu[i].yaw_rate;
      diff_ay[i] = p->imu[i + 2].ay - 2 * p->imu[i + 1].ay + p->imu[i].ay;
      diff_ax[i] = p->imu[i + 2].ax - 2 * p->imu[i + 1].ax + p->imu[i].ax;
    }
    const double half = o.yaw_rate_noise_window_s;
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
      while (lo < diff.size() && p->imu[lo].t < tk - half) ++lo;
      hi = std::max(hi, lo);
      while (hi < diff.size() && p->imu[hi + 2].t <= tk + half) ++hi;
      if (hi - lo < 8) continue;
      rate_noise[k] = robust_sd(diff, lo, hi);
      if (o.yaw_accel_ratio_from_samples) ay_noise[k] = robust_sd(diff_ay, lo, hi);
      if (o.accel_noise_scales_with_s_a) ax_noise[k] = robust_sd(diff_ax, lo, hi);
    }
  }
  // Samples per knot interval (the a_y mean's variance is the samples' over their count).
  std::vector<int> samples_in(K - 1, 0);
  for (const ImuPoint& q : p->imu) {
    const int k = static_cast<int>(std::floor(q.t / dt));
    if (k >= 0 && k < K - 1) ++samples_in[k];
  }
  for (int k = 0; k + 1 < K; ++k) {
    const double c = p->covered_s[k];
    // A = sum a_x h over n samples of about c / n each: its noise variance sd^2 c^2 / n, as a
    // share of the factor's sigma^2 = accel_noise^2 c.
    const double ax = 0.5 * (ax_noise[k] + ax_noise[k + 1]);
    if (ax > 0 && samples_in[k] > 0 && c > 0)
      p->accel[k].accel_noise_fraction = std::min(
          1.0, ax * ax * c / (samples_in[k] * o.accel_noise_m_s_rts * o.accel_noise_m_s_rts));
    LateralIncrement& l = p->lateral[k];
    if (c > 0) {
      l.accel_y_mean_m_s2 = lat_sum[k][0] / c;
      l.omega_w0_rad_s = lat_sum[k][1] / c;
      l.omega_w1_rad_s = lat_sum[k][2] / c;
      l.weight_c0 = lat_sum[k][3] / c;
      l.weight_c1 = lat_sum[k][4] / c;
    }
    l.omega_dot_mean_rad_s2 = (rate_at_knot[k + 1] - rate_at_knot[k]) / dt;
    // Its noise: sum over the samples of (weight at k+1 - weight at k)^2, times the samples'
    // noise variance, / dt^2 (the windows overlap: merged by sample index).
    if (o.yaw_accel_errors_in_variables) {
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

  // --- per knot: magnetometer mean and stationary test
  p->mag.assign(K, MagnetometerSample{});
  p->mag_ok.assign(K, 0);
  p->mag_measured.assign(K, 0);
  p->stationary.assign(K, 0);
  {
    size_t lo = 0;
    for (int k = 0; k < K; ++k) {
      const double tk = k * dt;
      while (lo < p->imu.size() && p->imu[lo].t < tk - 0.5 * dt) ++lo;
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      double roll = 0, pitch = 0;
      int n = 0;
      for (size_t i = lo; i < p->imu.size() && p->imu[i].t < tk + 0.5 * dt; ++i) {
        if (!p->imu[i].mag_ok) continue;
        m += p->imu[i].mag;
        roll += p->imu[i].roll;
        pitch += p->imu[i].pitch;
        ++n;
      }
      if (n > 0) {
        p->mag[k].mag_gauss = m / n;
        p->mag[k].roll_rad = roll / n;
        p->mag[k].pitch_rad = pitch / n;
        p->mag_ok[k] = p->mag_measured[k] = 1;
      }
    }
  }
  {
    // Per knot: the IMU's stillness and what a nearby fix says (1 slow, 0 moving, -1 none).
    const double half = 0.5 * o.stationary_window_s;
    size_t lo = 0, fi = 0;
    std::vector<char> still(K, 0), imu_still(K, 0);
    std::vector<double> vib(K, kNaN), rate_mean(K, kNaN), rate_sd(K, kNaN);
    std::vector<int> gps_slow(K, -1);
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
      if (n < 5) continue;
      auto sd = [n](double a, double b) {
        return std::sqrt(std::max(0.0, b / n - (a / n) * (a / n)));
      };
      vib[k] = std::max(sd(x1, x2), sd(y1, y2));
      rate_mean[k] = s1 / n;
      rate_sd[k] = sd(s1, s2);
      while (fi < p->fixes.size() && p->fixes[fi].t < tk - 1.5) ++fi;
      for (size_t j = fi; j < p->fixes.size() && p->fixes[j].t <= tk + 1.5; ++j) {
        const FixPoint& f = p->fixes[j];
        if (f.excluded || !std::isfinite(f.speed)) continue;
        if (f.speed > o.stationary_gps_speed_m_s) {
          gps_slow[k] = 0;
          break;
        }
        gps_slow[k] = 1;
      }
    }
    // Engines and mounts idle differently: where GPS says slow, the IMU thresholds widen to
    // 1.5x the median of those knots (a car mostly stands when GPS says slow).
    double vib_thr = o.stationary_accel_std_m_s2, sd_thr = o.stationary_gyro_std_rad_s;
    {
      std::vector<double> v, g;
      for (int k = 0; k < K; ++k)
        if (gps_slow[k] == 1 && std::isfinite(vib[k])) {
          v.push_back(vib[k]);
          g.push_back(rate_sd[k]);
        }
      if (v.size() >= 10) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        std::nth_element(g.begin(), g.begin() + g.size() / 2, g.end());
        vib_thr = std::max(vib_thr, 1.5 * v[v.size() / 2]);
        sd_thr = std::max(sd_thr, 1.5 * g[g.size() / 2]);
      }
    }
    for (int k = 0; k < K; ++k)
      imu_still[k] = std::isfinite(vib[k]) && std::abs(rate_mean[k]) < o.stationary_gyro_rad_s &&
                     rate_sd[k] < sd_thr &&
                     vib[k] < (gps_slow[k] == 1 ? vib_thr : o.stationary_accel_std_m_s2);
    // Smooth cruising can be as quiet as idling: where no fix is near (dropouts, outages) the
    // IMU must be as still as at the stops GPS confirmed (their idle vibration, learned here).
    std::vector<double> idle;
    for (int k = 0; k < K; ++k)
      if (gps_slow[k] == 1 && imu_still[k]) idle.push_back(vib[k]);
    double tight = o.stationary_accel_std_m_s2;
    if (idle.size() >= 10) {
      std::nth_element(idle.begin(), idle.begin() + idle.size() / 2, idle.end());
      tight = std::min(tight, 2.0 * idle[idle.size() / 2]);
    }
    // ...and, on a smooth road, even that can be cruising: there the speed accel x integrates
    // to from the fixes on either side of the gap must have come down to a stop as well.
    const std::vector<double> gap_speed = GapSpeedFromAccel(*p, gps_slow);
    int cruising = 0;
    for (int k = 0; k < K; ++k) {
      const bool quiet = gps_slow[k] == -1 && vib[k] < tight;
      const bool slow = gap_speed[k] < o.stationary_gap_speed_m_s;
      cruising += imu_still[k] && quiet && !slow;
      still[k] = imu_still[k] && (gps_slow[k] == 1 || (quiet && slow));
    }
    if (cruising > 0)
      p->notes.push_back(
          Printf("stationary detection: %d knots without a fix near as still as idling, yet by the "
                 "accel's count from the fixes either side moving at %.1f m/s or more: not stops",
                 cruising, o.stationary_gap_speed_m_s));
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
    const int min_run = std::max(2, static_cast<int>(std::ceil(o.min_stationary_s / dt)));
    for (int k = 0; k < K;) {
      if (!still[k]) {
        ++k;
        continue;
      }
      int e = k;
      while (e < K && still[e]) ++e;
      // Trim the ends: a knot within half a window of moving off may already roll.
      const int trim = static_cast<int>(std::ceil(half / dt));
      if (e - k >= min_run)
        for (int i = k + trim; i < e - trim; ++i) p->stationary[i] = 1;
      k = e;
    }
  }

  // --- bias knots
  p->bias_dt = o.bias_knot_interval_s;
  p->num_bias = static_cast<int>(std::floor((K - 1) * dt / p->bias_dt)) + 1;
  p->bias_index.resize(K - 1);
  for (int k = 0; k + 1 < K; ++k)
    p->bias_index[k] =
        std::min(p->num_bias - 1, static_cast<int>(std::floor((k + 0.5) * dt / p->bias_dt)));

  double sr = 0, sp = 0;
  for (const ImuPoint& q : p->imu) {
    sr += q.roll;
    sp += q.pitch;
  }
  p->mean_roll = sr / p->imu.size();
  p->mean_pitch = sp / p->imu.size();
  return Status::Ok();
}

// The classical initial values: GPS-interpolated position and speed, the baseline's
// complementary-filter heading (else the de-biased gyro's) aligned to GPS course with a slowly
// varying offset, the baseline's gyro bias and x_c, magnetometer calibration by linear least
// squares of the field against that heading. base may be null.
void Initialise(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                const SmootherInitialValues* base, State* s, std::vector<std::string>* notes) {
  const int K = p.num_knots;
  const double dt = p.dt;
  s->heading.assign(K, 0.0);
  s->speed.assign(K, 0.0);
  s->position.assign(K, {0.0, 0.0});
  s->gyro_bias.assign(p.num_bias, 0.0);
  s->accel_bias.assign(p.num_bias, 0.0);
  const double t_end = (K - 1) * dt;
  s->wander.assign(static_cast<size_t>(std::floor(t_end / o.gps_wander_knot_interval_s)) + 2,
                   {0.0, 0.0});

  std::vector<double> ft, fe, fn, fs_t, fs;
  for (const FixPoint& f : p.fixes) {
    if (f.excluded) continue;
    ft.push_back(f.t);
    fe.push_back(f.en.x());
    fn.push_back(f.en.y());
    if (std::isfinite(f.speed)) {
      fs_t.push_back(f.t);
      fs.push_back(f.speed);
    }
  }
  for (int k = 0; k < K; ++k) {
    const double t = k * dt;
    s->position[k] = {InterpLinear(ft, fe, t), InterpLinear(ft, fn, t)};
    s->speed[k] = fs.empty() ? 0.0 : InterpLinear(fs_t, fs, t);
    if (p.stationary[k]) s->speed[k] = 0.0;
  }

  // Gyro bias from the stops.
  double bsum = 0;
  int bn = 0;
  for (int k = 0; k + 1 < K; ++k)
    if (p.stationary[k] && p.stationary[k + 1] && p.covered_s[k] > 0) {
      bsum += p.dpsi[k] / p.covered_s[k];
      ++bn;
    }
  const double bg0 = bn > 0 ? bsum / bn : 0.0;
  std::fill(s->gyro_bias.begin(), s->gyro_bias.end(), bg0);

  // Gyro heading, then the offset to GPS course, smoothed over +-30 s.
  std::vector<double> gyro(K, 0.0);
  for (int k = 0; k + 1 < K; ++k) gyro[k + 1] = gyro[k] + p.dpsi[k] - bg0 * p.covered_s[k];
  // The classical pipeline's values where it has them (else the above stays): its gyro bias,
  // interpolated between the stops, and its complementary-filter heading, which then gets the
  // same alignment to GPS course (the filter's own D and slow errors removed).
  if (base && base->t_s.size() > 1) {
    const SmootherInitialValues& bs = *base;
    std::vector<double> bt(bs.t_s.size());
    for (size_t i = 0; i < bt.size(); ++i) bt[i] = bs.t_s[i] - p.t0_unix;
    if (bs.gyro_bias_rad_s.size() == bt.size())
      for (int j = 0; j < p.num_bias; ++j) {
        const double b = InterpLinear(bt, bs.gyro_bias_rad_s, (j + 0.5) * p.bias_dt);
        if (std::isfinite(b)) s->gyro_bias[j] = b;
      }
    if (bs.heading_rad.size() == bt.size()) {
      // Unwrapped at the baseline's own rate before interpolating: between two samples either
      // side of +-180 deg a linear interpolation of the wrapped angle lands near 0, and the
      // knots' unwrapping then loses a whole turn (seen on a simulated drive: the solution
      // converged 360 deg off over half the drive).
      std::vector<double> unwrapped(bs.heading_rad.size());
      for (size_t i = 0; i < unwrapped.size(); ++i) {
        const double raw = bs.heading_rad[i];
        unwrapped[i] = i == 0 || !std::isfinite(unwrapped[i - 1])
                           ? raw
                           : unwrapped[i - 1] + Wrap(raw - unwrapped[i - 1]);
      }
      std::vector<double> filt(K);
      bool ok = true;
      for (int k = 0; k < K && ok; ++k) {
        filt[k] = InterpLinear(bt, unwrapped, k * dt);
        ok = std::isfinite(filt[k]);
      }
      if (ok) {
        gyro = filt;
        notes->push_back("initial values: the baseline's heading and gyro bias, aligned to GPS");
      }
    }
  }
  std::vector<double> ct, cd;
  {
    std::vector<double> kt(K);
    for (int k = 0; k < K; ++k) kt[k] = k * dt;
    double prev = 0;
    bool have = false;
    for (const FixPoint& f : p.fixes) {
      if (f.excluded || !std::isfinite(f.course) || !(f.speed > 3.0)) continue;
      double d = f.course - InterpLinear(kt, gyro, f.t);
      if (have) d = prev + Wrap(d - prev);
      prev = d;
      have = true;
      ct.push_back(f.t);
      cd.push_back(d);
    }
  }
  std::vector<double> smooth(cd.size());
  for (size_t i = 0, lo = 0, hi = 0; i < cd.size(); ++i) {
    while (ct[lo] < ct[i] - 30.0) ++lo;
    while (hi < cd.size() && ct[hi] <= ct[i] + 30.0) ++hi;
    std::vector<double> w(cd.begin() + lo, cd.begin() + hi);
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    smooth[i] = w[w.size() / 2];  // median: robust to course noise at low speed
  }
  for (int k = 0; k < K; ++k)
    s->heading[k] = gyro[k] + (smooth.empty() ? 0.0 : InterpLinear(ct, smooth, k * dt));
  if (smooth.empty()) notes->push_back("no GPS course: heading initialised from the gyro alone");

  // Magnetometer: u(psi) = A m_h + c, A = R(-D) S_h (polar decomposition), b_h = -A^-1 c.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
  double mz = 0;
  int nm = 0;
  for (int k = 0; k < K; ++k) {
    if (!p.mag_ok[k]) continue;
    const Eigen::Vector3d& m = p.mag[k].mag_gauss;
    const Eigen::Vector3d row(m.x(), m.y(), 1.0);
    const Eigen::Vector2d u(std::cos(s->heading[k]), -std::sin(s->heading[k]));
    ata += row * row.transpose();
    atb += row * u.transpose();
    mz += m.z();
    ++nm;
  }
  bool fitted = false;
  if (nm > 20) {
    const Eigen::Matrix<double, 3, 2> x = ata.ldlt().solve(atb);
    Eigen::Matrix2d a;
    a << x(0, 0), x(1, 0), x(0, 1), x(1, 1);
    const Eigen::Vector2d c(x(2, 0), x(2, 1));
    Eigen::JacobiSVD<Eigen::Matrix2d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix2d r = svd.matrixU() * svd.matrixV().transpose();
    if (a.determinant() > 0 && svd.singularValues()(1) > 0.2 * svd.singularValues()(0)) {
      const Eigen::Matrix2d sym =
          svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
      const Eigen::Vector2d b = -a.inverse() * c;
      s->hard_iron = {b.x(), b.y(), 0.0};
      s->soft_h = {sym(0, 0), sym(0, 1), sym(1, 1)};
      s->heading_offset = std::atan2(-r(1, 0), r(0, 0));
      fitted = true;
    }
  }
  if (!fitted) {
    notes->push_back("magnetometer initial fit failed; started from the mean field");
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (int k = 0; k < K; ++k)
      if (p.mag_ok[k]) {
        mean += p.mag[k].mag_gauss;
        ++n;
      }
    if (n > 0) mean /= n;
    double rad = 0;
    for (int k = 0; k < K; ++k)
      if (p.mag_ok[k]) rad += (p.mag[k].mag_gauss - mean).head<2>().norm();
    rad = n > 0 && rad > 0 ? rad / n : 0.2;
    s->hard_iron = {mean.x(), mean.y(), 0.0};
    s->soft_h = {1.0 / rad, 0.0, 1.0 / rad};
  }
  if (prior) {
    // The circles run's iron, in the smoother's gauge: keep its shape, fit only the scale.
    s->hard_iron = {prior->calibration.hard_iron_gauss.x(), prior->calibration.hard_iron_gauss.y(),
                    prior->calibration.hard_iron_gauss.z()};
  }
  const double scale =
      std::sqrt(std::max(1e-9, s->soft_h[0] * s->soft_h[2] - s->soft_h[1] * s->soft_h[1]));
  s->soft_v = {0.0, 0.0, scale};
  // Vertical: the corrected field's z is tan(dip) in the B_h = 1 gauge.
  const double cz =
      std::tan(p.inclination_deg * kDeg) * std::cos(p.mean_pitch) * std::cos(p.mean_roll);
  if (!prior && nm > 0) s->hard_iron[2] = mz / nm - cz / scale;
  s->x_c = o.x_c_prior_m;
  if (base && std::isfinite(base->x_c_m) &&
      std::abs(base->x_c_m - o.x_c_prior_m) < 2.0 * o.x_c_prior_sigma_m)
    s->x_c = base->x_c_m;
  s->accel_x_arm = s->x_c;
  s->velocity_scale = 1.0;
  s->time_offset = 0.0;
  s->lateral_bias = 0.0;
}

class ProgressForwarder : public ceres::IterationCallback {
 public:
  ProgressForwarder(const SmootherProgressCallback& cb, std::string stage, Clock::time_point t0)
      : cb_(cb), stage_(std::move(stage)), t0_(t0) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (cb_) cb_({stage_, s.iteration, s.cost, Seconds(t0_)});
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const SmootherProgressCallback& cb_;
  std::string stage_;
  Clock::time_point t0_;
};

// Stops the solve when a successful step lowered the cost by less than tolerance (absolute:
// SmootherOptions::cost_tolerance).
class CostChangeConvergence : public ceres::IterationCallback {
 public:
  explicit CostChangeConvergence(double tolerance) : tolerance_(tolerance) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    // Not while the trust region is small: a step held back by damping gains little for that
    // reason, not because the optimum is near.
    if (s.iteration > 0 && s.step_is_successful && s.cost_change < tolerance_ &&
        s.trust_region_radius >= 1e4) {
      converged_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool converged() const { return converged_; }

 private:
  double tolerance_;
  bool converged_ = false;
};

struct Built {
  std::unique_ptr<ceres::Problem> problem;
  size_t gps_used = 0, gps_velocity_used = 0;
  std::vector<ceres::ResidualBlockId> lateral;  // moving intervals only
  std::vector<int> lateral_index;               // their interval k
  std::vector<ceres::ResidualBlockId> accel;
  std::vector<int> accel_index;
};

// Builds the problem over state s. The GPS brackets are chosen with tau_bracket.
Built Build(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
            double tau_bracket, State* s) {
  Built out;
  ceres::Problem::Options popt;
  out.problem = std::make_unique<ceres::Problem>(popt);
  ceres::Problem& pr = *out.problem;
  const int K = p.num_knots;
  const double dt = p.dt;

  // Ownership of the loss functions goes to the problem; each is shared by its factor family.
  ceres::LossFunction* gps_loss = new ceres::HuberLoss(o.gps_huber_sigmas);
  ceres::LossFunction* mag_loss = new ceres::CauchyLoss(o.mag_cauchy_sigmas);
  ceres::LossFunction* lateral_loss = new ceres::HuberLoss(o.lateral_huber_sigmas);

  for (int k = 0; k < K; ++k) {
    pr.AddParameterBlock(&s->heading[k], 1);
    pr.AddParameterBlock(&s->speed[k], 1);
    pr.AddParameterBlock(s->position[k].data(), 2);
  }
  auto add_kinematics = [&](int k) {
    const double q = o.kinematics_noise_m_rts * o.kinematics_noise_m_rts * dt;
    pr.AddResidualBlock(KinematicsFactor::Create(dt, Eigen::Matrix2d::Identity() * q), nullptr,
                        s->position[k].data(), s->position[k + 1].data(), &s->heading[k],
                        &s->heading[k + 1], &s->speed[k], &s->speed[k + 1]);
  };
  for (int k = 0; k + 1 < K; ++k) {
    const double c = p.covered_s[k];
    if (c < 0.25 * dt) {
      // An IMU gap: nothing measures the turn or the acceleration, but the car still moves
      // continuously. The kinematics keep tying the positions to heading and speed, which may
      // change as much as a car does (loose random walks); without them the two sides of the
      // gap were held together by GPS alone and the time offset drifted.
      pr.AddResidualBlock(BiasRandomWalkFactor::Create(o.gap_heading_walk_rad_rts, dt), nullptr,
                          &s->heading[k], &s->heading[k + 1]);
      pr.AddResidualBlock(BiasRandomWalkFactor::Create(o.gap_speed_walk_m_s_rts, dt), nullptr,
                          &s->speed[k], &s->speed[k + 1]);
      add_kinematics(k);
      continue;
    }
    const int j = p.bias_index[k];
    pr.AddResidualBlock(
        GyroIntegrationFactor::Create(p.dpsi[k], c, o.gyro_noise_rad_rts * std::sqrt(c)), nullptr,
        &s->heading[k], &s->heading[k + 1], &s->gyro_bias[j]);
    const bool stopped = p.stationary[k] && p.stationary[k + 1];
    if (!stopped) {
      // While the car stands accel x is idle vibration: it would pull the scale towards 0.
      const ceres::ResidualBlockId aid = pr.AddResidualBlock(
          AccelVelocityFactor::Create(p.accel[k], o.accel_noise_m_s_rts * std::sqrt(c)), nullptr,
          &s->speed[k], &s->speed[k + 1], &s->accel_bias[j], &s->velocity_scale,
          AccelXArm(s, o.accel_x_arm_is_x_c));
      // The walk's check looks where GPS holds the speed (not in outage windows).
      if (c > 0.9 * dt && !InAny(p.t0_unix + (k + 0.5) * dt, o.gps_excluded_s)) {
        out.accel.push_back(aid);
        out.accel_index.push_back(k);
      }
    } else {
      pr.AddResidualBlock(StationaryHeadingFactor::Create(o.stationary_heading_sigma_rad), nullptr,
                          &s->heading[k], &s->heading[k + 1]);
    }
    const ceres::ResidualBlockId lateral_id = pr.AddResidualBlock(
        LateralAccelFactor::Create(p.lateral[k], o.lateral_noise_m_s2_rts / std::sqrt(c)),
        lateral_loss, &s->speed[k], &s->speed[k + 1], &s->gyro_bias[j], &s->x_c, &s->lateral_bias);
    if (!stopped && c > 0.9 * dt) {
      out.lateral.push_back(lateral_id);
      out.lateral_index.push_back(k);
    }
    add_kinematics(k);
  }
  for (int k = 0; k < K; ++k) {
    if (p.stationary[k])
      pr.AddResidualBlock(ZeroVelocityFactor::Create(o.zero_velocity_sigma_m_s), nullptr,
                          &s->speed[k]);
    if (p.mag_ok[k]) {
      const double var = MagnetometerKnotVariance(o, s->speed[k], dt);
      pr.AddResidualBlock(
          MagnetometerFactor::Create(p.mag[k], 1.0, Eigen::Matrix2d::Identity() * var), mag_loss,
          &s->heading[k], s->hard_iron.data(), s->soft_h.data(), s->soft_v.data(),
          &s->heading_offset);
    }
  }
  const double tw = o.gps_wander_knot_interval_s;
  const int num_wander = static_cast<int>(s->wander.size());
  for (const FixPoint& f : p.fixes) {
    if (f.excluded) continue;
    const double t_imu = f.t - tau_bracket;
    const int k = std::clamp(static_cast<int>(std::floor(t_imu / dt)), 0, K - 2);
    const int i = std::clamp(static_cast<int>(std::floor(f.t / tw)), 0, num_wander - 2);
    const double beta = std::clamp(f.t / tw - i, 0.0, 1.0);
    pr.AddResidualBlock(
        GpsPositionFactor::Create(f.en, f.t, k * dt, dt, beta,
                                  Eigen::Matrix2d::Identity() * f.sigma_m * f.sigma_m),
        gps_loss, s->position[k].data(), s->position[k + 1].data(), &s->heading[k],
        &s->heading[k + 1], &s->time_offset, &s->antenna_x, s->wander[i].data(),
        s->wander[i + 1].data());
    ++out.gps_used;
    // The acceleration's span: gps_velocity_span_knots (at least 1: the span's knots are other
    // blocks than the bracket's) either side of the bracket. A fix too near the drive's ends
    // for one goes without its velocity.
    const int span = std::max(1, o.gps_velocity_span_knots);
    const int a = k - span, b = k + 1 + span;
    if (o.use_gps_velocity && f.receiver_velocity && f.speed >= o.gps_velocity_min_speed_m_s &&
        a >= 0 && b < K) {
      const double sv = o.gps_velocity_sigma_m_s * f.hdop;
      pr.AddResidualBlock(
          GpsVelocityFactor::Create(
              f.speed * Eigen::Vector2d(std::sin(f.course), std::cos(f.course)), f.t, tau_bracket,
              k * dt, dt, a * dt, b * dt, Eigen::Matrix2d::Identity() * sv * sv),
          gps_loss, &s->heading[k], &s->heading[k + 1], &s->speed[k], &s->speed[k + 1],
          &s->time_offset, &s->antenna_x, &s->heading[a], &s->heading[b], &s->speed[a],
          &s->speed[b]);
      ++out.gps_velocity_used;
    }
  }
  for (int i = 0; i + 1 < num_wander; ++i)
    pr.AddResidualBlock(GpsWanderFactor::Create(o.gps_wander_sigma_m, o.gps_wander_tau_s, tw),
                        nullptr, s->wander[i].data(), s->wander[i + 1].data());
  // The wander's level is what GPS cannot tell from the truth: its stationary distribution is
  // the prior (on the first knot; the process carries it).
  pr.AddResidualBlock(PriorFactor<2>::Create(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() *
                                                                          o.gps_wander_sigma_m *
                                                                          o.gps_wander_sigma_m),
                      nullptr, s->wander[0].data());
  for (int j = 0; j + 1 < p.num_bias; ++j) {
    pr.AddResidualBlock(BiasRandomWalkFactor::Create(o.gyro_bias_walk_rad_s_rts, p.bias_dt),
                        nullptr, &s->gyro_bias[j], &s->gyro_bias[j + 1]);
    pr.AddResidualBlock(BiasRandomWalkFactor::Create(o.accel_bias_walk_m_s2_rts, p.bias_dt),
                        nullptr, &s->accel_bias[j], &s->accel_bias[j + 1]);
  }
  // Bias knots no interval uses (IMU gaps at the end) still need to be determined.
  for (int j = 0; j < p.num_bias; ++j) {
    if (!pr.HasParameterBlock(&s->gyro_bias[j])) pr.AddParameterBlock(&s->gyro_bias[j], 1);
    if (!pr.HasParameterBlock(&s->accel_bias[j])) pr.AddParameterBlock(&s->accel_bias[j], 1);
  }

  // --- priors, each with why
  // x_c: a dashboard mount sits about a metre ahead of the rear axle; weak, the lateral factor
  // decides where the drive has turns.
  pr.AddResidualBlock(PriorFactor<1>::Create(o.x_c_prior_m, o.x_c_prior_sigma_m), nullptr, &s->x_c);
  // accel x's own arm, where it has one: the same prior (a drive without turns leaves it there).
  if (!o.accel_x_arm_is_x_c)
    pr.AddResidualBlock(PriorFactor<1>::Create(o.x_c_prior_m, o.x_c_prior_sigma_m), nullptr,
                        &s->accel_x_arm);
  // s_a: an accelerometer's scale is within a few percent of 1.
  pr.AddResidualBlock(PriorFactor<1>::Create(1.0, o.velocity_scale_prior_sigma), nullptr,
                      &s->velocity_scale);
  // tau: receive latency of a GPS puck is well under a second.
  if (o.estimate_time_offset) {
    pr.AddResidualBlock(PriorFactor<1>::Create(0.0, o.time_offset_prior_sigma_s), nullptr,
                        &s->time_offset);
  } else {
    pr.SetParameterBlockConstant(&s->time_offset);
  }
  // x_a: a puck on the dashboard or the roof sits 0-2 m ahead of the rear axle; weak, the turns
  // decide (in them the antenna's track and course lead the axle's).
  if (o.estimate_antenna_arm) {
    pr.AddResidualBlock(PriorFactor<1>::Create(o.antenna_x_prior_m, o.antenna_x_prior_sigma_m),
                        nullptr, &s->antenna_x);
  } else {
    pr.SetParameterBlockConstant(&s->antenna_x);
  }
  // b_y: mounting roll and accel y offset, a fraction of a m/s^2.
  pr.AddResidualBlock(PriorFactor<1>::Create(0.0, o.lateral_bias_prior_sigma_m_s2), nullptr,
                      &s->lateral_bias);
  // Vertical iron: driving barely sees it (tilts of a few degrees). b_z from the dipole dip
  // (c_z = tan(dip) in the B_h = 1 gauge), S_xz = S_yz = 0, S_zz = horizontal scale.
  const double scale =
      std::sqrt(std::max(1e-9, s->soft_h[0] * s->soft_h[2] - s->soft_h[1] * s->soft_h[1]));
  if (o.estimate_vertical_iron) {
    const double dip = p.inclination_deg * kDeg;
    const double dcz = o.inclination_sigma_deg * kDeg / (std::cos(dip) * std::cos(dip));
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov(0, 0) = cov(1, 1) = 1.0;  // horizontal hard iron: unconstrained by this prior
    cov(2, 2) = std::pow(dcz / scale, 2);
    Eigen::Vector3d b0(s->hard_iron[0], s->hard_iron[1], s->hard_iron[2]);
    if (prior) {
      // The circles calibration: its hard iron with at least the floor sigma.
      for (int i = 0; i < 3; ++i) {
        double sg = prior->sigma.hard_iron_gauss[i];
        if (!std::isfinite(sg) || sg <= 0) sg = 0.0;
        sg = std::max(sg, o.calibration_prior_min_sigma_gauss);
        if (i < 2)
          cov(i, i) = sg * sg;
        else
          cov(2, 2) = std::min(cov(2, 2), sg * sg);
      }
      b0 = prior->calibration.hard_iron_gauss;
    }
    pr.AddResidualBlock(PriorFactor<3>::Create(b0, cov), nullptr, s->hard_iron.data());
    const double sv = o.vertical_soft_iron_prior_rel * scale;
    pr.AddResidualBlock(PriorFactor<3>::Create(Eigen::Vector3d(0.0, 0.0, scale),
                                               Eigen::Matrix3d::Identity() * sv * sv),
                        nullptr, s->soft_v.data());
    // S_xz, S_yz as initialised (0): see estimate_vertical_coupling.
    if (!o.estimate_vertical_coupling)
      pr.SetManifold(s->soft_v.data(), new ceres::SubsetManifold(3, {0, 1}));
  } else {
    pr.SetParameterBlockConstant(s->soft_v.data());
    pr.SetManifold(s->hard_iron.data(), new ceres::SubsetManifold(3, {2}));
    if (prior) {
      Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
      for (int i = 0; i < 2; ++i) {
        double sg = prior->sigma.hard_iron_gauss[i];
        if (!std::isfinite(sg) || sg <= 0) sg = 0.0;
        sg = std::max(sg, o.calibration_prior_min_sigma_gauss);
        cov(i, i) = sg * sg;
      }
      pr.AddResidualBlock(PriorFactor<3>::Create(prior->calibration.hard_iron_gauss, cov), nullptr,
                          s->hard_iron.data());
    }
  }
  return out;
}

// Diagonal of H^-1 for every parameter of the problem (selected inversion of H = J^T J by the
// Takahashi recursion on its sparse LDL^T factor), in the order of `blocks`.
bool MarginalVariances(ceres::Problem& problem, const std::vector<double*>& blocks,
                       std::vector<double>* variance) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = 2;
  ceres::CRSMatrix crs;
  double cost = 0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) return false;
  const int n = crs.num_cols;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r)
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i)
      trip.emplace_back(r, crs.cols[i], crs.values[i]);
  Eigen::SparseMatrix<double> j(crs.num_rows, n);
  j.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> h = Eigen::SparseMatrix<double>(j.transpose() * j);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.compute(h);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::SparseMatrix<double>& l = ldlt.matrixL();  // unit lower, column-major
  const Eigen::VectorXd d = ldlt.vectorD();
  // Z = (P H P^T)^-1 on the pattern of L: for j from n-1 down,
  //   Z_ij = -sum_{k>j, L_kj != 0} L_kj Z_ki  (i > j in the pattern of column j)
  //   Z_jj = 1/d_j - sum_{k>j} L_kj Z_kj.
  const int* outer = l.outerIndexPtr();
  const int* inner = l.innerIndexPtr();
  const double* val = l.valuePtr();
  std::vector<double> z(l.nonZeros(), 0.0), zdiag(n, 0.0);
  auto find = [&](int row, int col) -> double {  // Z(row, col), row >= col
    if (row == col) return zdiag[col];
    const int* b = inner + outer[col];
    const int* e = inner + outer[col + 1];
    const int* it = std::lower_bound(b, e, row);
    if (it == e || *it != row) return 0.0;  // outside the pattern: not needed for the diagonal
    return z[it - inner];
  };
  for (int c = n - 1; c >= 0; --c) {
    const int b = outer[c], e = outer[c + 1];
    int start = b;
    while (start < e && inner[start] <= c) ++start;  // skip a stored unit diagonal if any
    for (int a = e - 1; a >= start; --a) {
      const int i = inner[a];
      double sum = 0;
      for (int q = start; q < e; ++q) {
        const int k = inner[q];
        sum += val[q] * (k >= i ? find(k, i) : find(i, k));
      }
      z[a] = -sum;
    }
    double sum = 0;
    for (int q = start; q < e; ++q) sum += val[q] * z[q];
    zdiag[c] = 1.0 / d[c] - sum;
  }
  // Undo the permutation: H^-1 = P^T Z P.
  const auto& perm = ldlt.permutationP();
  variance->assign(n, kNaN);
  for (int i = 0; i < n; ++i) (*variance)[i] = zdiag[perm.indices()[i]];
  return true;
}

double Sqrt0(double v) { return v >= 0 ? std::sqrt(v) : kNaN; }

// How many knot intervals make span_s (at least one).
int KnotIntervals(const Prepared& p, double span_s) {
  return std::max(1, static_cast<int>(std::lround(span_s / p.dt)));
}

// The noise density the residuals ids (of intervals index) show at the solution: the robust
// (MAD) scale of the whitened residuals times the density they were whitened with. NaN with
// fewer than min_blocks blocks.
// The errors are correlated over seconds (slip, body roll, road), so the scale is taken of means
// over block_n consecutive intervals: a density is sigma(mean over T) * sqrt(T), which for white
// noise is the same at every T and for correlated noise grows with T.
double MeasuredDensity(const Built& b, const std::vector<ceres::ResidualBlockId>& ids,
                       const std::vector<int>& index, double density, int block_n,
                       size_t min_blocks = 30) {
  std::vector<double> a;
  a.reserve(ids.size() / block_n + 1);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    double r = 0, cost = 0;
    if (!b.problem->EvaluateResidualBlock(ids[i], false, &cost, &r, nullptr)) continue;
    // whitened r = e / (density / sqrt(c)): the mean of r over a block of equal c, divided by
    // sqrt(block_n), has the density's scale when the noise is white.
    if (index[i] != index[i > 0 ? i - 1 : 0] + (i > 0 ? 1 : 0)) {
      sum = 0;
      n = 0;
    }
    sum += r;
    ++n;
    if (n == block_n) {
      a.push_back(std::abs(sum) / std::sqrt(static_cast<double>(block_n)));
      sum = 0;
      n = 0;
    }
  }
  if (a.size() < min_blocks) return kNaN;
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return 1.4826 * a[a.size() / 2] * density;
}

// The lateral factor's error at the solution, knot by knot, against the samples' white noise
// in it (LateralIncrement::accel_y_mean_variance): the robust variance of the errors, less
// their yaw-acceleration part (x_c^2 s_w^2), over the median white variance. Slow errors (the
// speed's, body roll, camber) are in the knot's error as much as the white noise is, and the
// errors-in-variables ratio needs all of it; NaN with too few knots.
double KnotErrorOverWhite(const Prepared& p, const State& s, const std::vector<int>& knots) {
  std::vector<double> e, white, eiv;
  for (int k : knots) {
    const LateralIncrement& l = p.lateral[k];
    if (!(l.accel_y_mean_variance_m2_s4 > 0)) continue;
    e.push_back(std::abs(LateralAccelFactor::Error(
        l, s.speed[k], s.speed[k + 1], s.gyro_bias[p.bias_index[k]], s.x_c, s.lateral_bias)));
    white.push_back(l.accel_y_mean_variance_m2_s4);
    eiv.push_back(s.x_c * s.x_c * l.omega_dot_variance_rad2_s4);
  }
  if (e.size() < 100) return kNaN;
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double sd = 1.4826 * median(e);
  return (sd * sd - median(eiv)) / median(white);
}

// The magnetometer's field residual at knot k (it must have magnetometer samples), gauss, body
// axes: the tilt-compensated corrected field minus the Earth field the heading gives.
Eigen::Vector2d KnotFieldResidual(const Prepared& p, const State& s, int k) {
  const double kscale =
      std::sqrt(std::max(1e-12, s.soft_h[0] * s.soft_h[2] - s.soft_h[1] * s.soft_h[1]));
  const Eigen::Vector2d h = MagnetometerFactor::Horizontal(p.mag[k], s.hard_iron.data(),
                                                           s.soft_h.data(), s.soft_v.data());
  const double mh = s.heading[k] - s.heading_offset;
  return (h - Eigen::Vector2d(std::cos(mh), -std::sin(mh))) / kscale;
}

// Its size at every knot, gauss (NaN where the knot has no factor).
std::vector<double> MagResidualGauss(const Prepared& p, const State& s) {
  std::vector<double> r(p.num_knots, kNaN);
  for (int k = 0; k < p.num_knots; ++k)
    if (p.mag_ok[k]) r[k] = KnotFieldResidual(p, s, k).norm();
  return r;
}

// Knots inside transient fields (SmootherOptions::reject_mag_transients): their magnetometer
// factors are dropped from p. Returns a note, empty when nothing was dropped.
std::string RejectMagTransients(const SmootherOptions& o, const State& s, Prepared* p) {
  const std::vector<double> r = MagResidualGauss(*p, s);
  std::vector<double> finite;
  for (double v : r)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.size() < 100) return "";
  std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
  // |r| of a 2-D normal error with sigma per axis has the median sigma sqrt(2 ln 2).
  const double sigma = finite[finite.size() / 2] / std::sqrt(2.0 * std::log(2.0));
  const double hi = std::max(o.mag_transient_min_gauss, o.mag_transient_reject_sigmas * sigma);
  const double lo = hi * o.mag_transient_extend_sigmas / o.mag_transient_reject_sigmas;
  const int K = p->num_knots;
  const int pad = static_cast<int>(std::lround(o.mag_transient_pad_s / p->dt));
  std::vector<char> drop(K, 0);
  int spans = 0, long_spans = 0;
  double peak = 0;
  for (int k = 0; k < K; ++k) {
    if (!(r[k] > hi)) continue;
    // Grow through the knots above `lo` (knots without a factor do not end the span).
    int a = k, e = k;
    while (a > 0 && !(r[a - 1] <= lo)) --a;
    while (e + 1 < K && !(r[e + 1] <= lo)) ++e;
    k = e;
    if ((e - a + 1) * p->dt > o.mag_transient_max_s) {
      ++long_spans;
      continue;
    }
    for (int q = std::max(0, a - pad); q <= std::min(K - 1, e + pad); ++q) drop[q] = 1;
    ++spans;
    for (int q = a; q <= e; ++q)
      if (std::isfinite(r[q])) peak = std::max(peak, r[q]);
  }
  const std::string kept = long_spans == 0
                               ? ""
                               : Printf("; %d longer than %.0f s kept (places, or the calibration)",
                                        long_spans, o.mag_transient_max_s);
  int n = 0;
  for (int k = 0; k < K; ++k) n += drop[k] && p->mag_ok[k];
  if (n == 0)
    return long_spans == 0
               ? ""
               : Printf("magnetometer: no transient field (threshold %.4f G)", hi) + kept;
  if (n > o.mag_transient_max_fraction * static_cast<double>(finite.size()))
    return Printf(
               "magnetometer: %d knots in %d spans are off the field by more than %.4f G, more "
               "than %.0f%% of the drive: kept (the calibration, not transients)",
               n, spans, hi, 100 * o.mag_transient_max_fraction) +
           kept;
  for (int k = 0; k < K; ++k)
    if (drop[k]) p->mag_ok[k] = 0;
  return Printf(
             "magnetometer: %d span%s of transient field (up to %.3f G; field residual scale "
             "%.4f G, threshold %.4f G) left out, %.1f s in all",
             spans, spans == 1 ? "" : "s", peak, sigma, hi, n * p->dt) +
         kept;
}

}  // namespace

Status RunSmoother(const Drive& drive, const SmootherOptions& o, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result) {
  const auto t_start = Clock::now();
  *result = SmootherResult{};
  Prepared p;
  Status st = Prepare(drive, o, &p);
  if (!st.ok() && st.message() == "mirrored") {
    Drive flipped = drive;
    for (GpsFix& f : flipped.gps) f.lon_deg = -f.lon_deg;
    const std::string note = p.notes.back();
    p = Prepared{};
    st = Prepare(flipped, o, &p);
    p.notes.insert(p.notes.begin(), note);
    result->gps_longitude_flipped = true;
  }
  if (!st.ok()) return st;
  result->notes = p.notes;
  // Initial values from the classical pipeline (DESIGN.md), filled by the job.
  const SmootherInitialValues* init =
      o.initialise_from_baseline && initial && initial->missing_note.empty() ? initial : nullptr;
  if (o.initialise_from_baseline && initial && !init)
    result->notes.push_back(initial->missing_note);
  State s;
  Initialise(p, o, prior, init, &s, &result->notes);
  if (o.reject_mag_transients) {
    // Transients out before the first solve, against the initial values (the baseline's
    // heading and the linear calibration): no solve of its own.
    const std::string note = RejectMagTransients(o, s, &p);
    if (!note.empty()) result->notes.push_back(note);
  }
  {
    Calibration& c = result->initial;
    c.hard_iron_gauss = Eigen::Vector3d(s.hard_iron[0], s.hard_iron[1], s.hard_iron[2]);
    c.heading_offset_deg = s.heading_offset / kDeg;
    c.gyro_bias_rad_s = s.gyro_bias.empty() ? 0 : s.gyro_bias[0];
    c.x_c_m = s.x_c;
  }

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  // The dense global columns (iron, x_c, offsets) wreck a naive ordering. With no
  // linear_solver_ordering given, Ceres 2.1 lets CHOLMOD choose a fill-reducing (approximate
  // minimum degree) ordering of the normal equations, which puts them last.
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.num_threads;
  so.function_tolerance = o.function_tolerance;
  so.initial_trust_region_radius = o.initial_trust_region_radius;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.update_state_every_iteration = false;

  Built built;
  double tau_bracket = 0.0;
  const auto t_solve = Clock::now();
  SmootherOptions eff = o;  // o with the noise levels the data showed
  bool lateral_adapted = !o.adapt_lateral_noise;
  bool walk_adapted = !o.adapt_accel_bias_walk;
  bool transients_checked = !o.reject_mag_transients;
  bool rebuild = true;
  for (int pass = 0; pass < 5; ++pass) {
    if (rebuild) built = Build(p, eff, prior, tau_bracket, &s);
    if (built.gps_used == 0) return Status::Error("smoother: every GPS fix was left out");
    ProgressForwarder fwd(progress, pass == 0 ? "solve" : "re-solve", t_start);
    // A solve whose residuals set the noise levels stops early (smoother.h): the solve that
    // follows, on the levels found, is the one that converges.
    const bool adapting = !lateral_adapted || !walk_adapted;
    CostChangeConvergence cost_test(adapting ? std::max(o.cost_tolerance, o.adapt_cost_tolerance)
                                             : o.cost_tolerance);
    so.callbacks = {&fwd, &cost_test};
    ceres::Solver::Summary summary;
    ceres::Solve(so, built.problem.get(), &summary);
    so.callbacks.clear();
    if (pass == 0) result->initial_cost = summary.initial_cost;
    result->iterations += static_cast<int>(summary.iterations.size()) - 1;
    result->final_cost = summary.final_cost;
    // Stopped by the cost test: Ceres says USER_SUCCESS; it is our convergence criterion.
    result->converged = summary.termination_type == ceres::CONVERGENCE || cost_test.converged();
    result->termination = cost_test.converged()
                              ? std::string("CONVERGENCE")
                              : ceres::TerminationTypeToString(summary.termination_type);
    result->num_parameters = summary.num_effective_parameters;
    result->num_residuals = summary.num_residuals;
    if (summary.termination_type == ceres::FAILURE)
      return Status::Error("smoother: Ceres failed: " + summary.message);
    bool again = false;
    if (!lateral_adapted) {
      // Vehicles and mounts differ most in this residual (vibration, slip, body roll): one
      // re-weighting to the level the drive shows, within [min, max] of the option.
      lateral_adapted = true;
      const double measured =
          MeasuredDensity(built, built.lateral, built.lateral_index, eff.lateral_noise_m_s2_rts,
                          KnotIntervals(p, o.lateral_adapt_block_s));
      if (std::isfinite(measured)) {
        const double d = std::clamp(measured, o.lateral_noise_m_s2_rts * o.lateral_adapt_min,
                                    o.lateral_noise_m_s2_rts * o.lateral_adapt_max);
        char note[160];
        std::snprintf(note, sizeof note,
                      "lateral noise density from the residuals: %.3f m/s^2 sqrt(s) (used %.3f)",
                      measured,
                      std::abs(d / eff.lateral_noise_m_s2_rts - 1.0) > o.lateral_adapt_deadband
                          ? d
                          : eff.lateral_noise_m_s2_rts);
        result->notes.push_back(note);
        if (std::abs(d / eff.lateral_noise_m_s2_rts - 1.0) > o.lateral_adapt_deadband) {
          again = true;
          eff.lateral_noise_m_s2_rts = d;
        }
      }
      if (o.yaw_accel_errors_in_variables && o.yaw_accel_ratio_from_samples) {
        const double f = KnotErrorOverWhite(p, s, built.lateral_index);
        if (std::isfinite(f) && f > 1.0) {
          for (LateralIncrement& l : p.lateral) l.accel_y_mean_variance_m2_s4 *= f;
          result->notes.push_back(
              Printf("lateral: the knots' a_y error variance is %.2f x the samples' white noise "
                     "(slow errors); the errors-in-variables ratio takes it",
                     f));
          if (f > 1.1) again = true;
        }
      }
    }
    if (!walk_adapted) {
      // The slow part of the accel error, which the bias walk should carry: one raise of the
      // walk where the residuals' means over a long block show more than the white density
      // allows for (smoother.h).
      walk_adapted = true;
      const double ratio =
          MeasuredDensity(built, built.accel, built.accel_index, eff.accel_noise_m_s_rts,
                          KnotIntervals(p, o.accel_walk_adapt_block_s), 10) /
          eff.accel_noise_m_s_rts;
      if (std::isfinite(ratio) && ratio > o.accel_walk_adapt_ratio) {
        const double f =
            std::min(std::pow(ratio / o.accel_walk_adapt_ratio, 2.0), o.accel_walk_adapt_max);
        result->notes.push_back(
            Printf("accel: residual means over %.0f s at %.2f x the white density (slow error: "
                   "pitch, grade); bias walk raised from %.4f to %.4f m/s^2 sqrt(s)",
                   o.accel_walk_adapt_block_s, ratio, eff.accel_bias_walk_m_s2_rts,
                   f * eff.accel_bias_walk_m_s2_rts));
        eff.accel_bias_walk_m_s2_rts *= f;
        again = true;
      }
    }
    // The receiver velocity's time-offset step is first order (GpsVelocityFactor): re-bracket
    // where tau moved further than the option from the brackets, and whenever the noise levels
    // call for a re-solve anyway.
    if (std::abs(s.time_offset - tau_bracket) > o.time_offset_rebracket_s) again = true;
    if (again) tau_bracket = s.time_offset;
    if (!transients_checked && (again || adapting)) {
      // Solved again anyway: look for transients once more, in the smaller residuals of the
      // solution (the check before the solve had the initial values' larger ones).
      transients_checked = true;
      const auto mag_kept = std::count(p.mag_ok.begin(), p.mag_ok.end(), 1);
      const std::string note = RejectMagTransients(o, s, &p);
      if (!note.empty()) result->notes.push_back("after the first solve, " + note);
      if (std::count(p.mag_ok.begin(), p.mag_ok.end(), 1) != mag_kept) again = true;
    }
    // The early-stopped solve's problem is unchanged: it goes on to the full tolerance.
    rebuild = again;
    if (!again && !adapting) break;
  }
  result->lateral_noise_m_s2_rts = eff.lateral_noise_m_s2_rts;
  result->accel_bias_walk_m_s2_rts = eff.accel_bias_walk_m_s2_rts;
  if (o.estimate_vertical_iron && !o.estimate_vertical_coupling)
    result->notes.push_back(
        "soft iron S_xz, S_yz held at 0 (sigma 0: not estimated): no drive tells them from the "
        "horizontal hard iron, which is therefore the effective centre heading needs");
  result->solve_s = Seconds(t_solve);
  result->gps_used = built.gps_used;
  result->gps_velocity_used = built.gps_velocity_used;
  if (built.gps_velocity_used > 0)
    result->notes.push_back(Printf(
        "GPS: the receiver's speed and course used at %zu of %zu fixes (sigma %.2f m/s x HDOP "
        "per axis; below %.1f m/s left out)",
        built.gps_velocity_used, built.gps_used, o.gps_velocity_sigma_m_s,
        o.gps_velocity_min_speed_m_s));
  for (const FixPoint& f : p.fixes) result->gps_excluded += f.excluded;

  // --- outputs
  result->frame = p.frame;
  const int K = p.num_knots;
  result->knots.resize(K);
  // b_a is solved against the IMU's own pitch, which carries the accelerometer's bias (its
  // level is the accelerometer's): g sin(pitch) holds b_x in it. Reported against the gyro's
  // level instead, where the correction found one: a pitch shift d (added to the IMU's) moves
  // g sin(pitch) by g d, and b_a by -g d.
  const bool ba_levelled = o.use_imu_attitude && p.tilt.applied;
  const double ba_shift = ba_levelled ? -kGravity * p.tilt.pitch_rad : 0.0;
  for (int k = 0; k < K; ++k) {
    SmootherKnot& n = result->knots[k];
    n.t_s = p.t0_unix + k * p.dt;
    n.east_m = s.position[k][0];
    n.north_m = s.position[k][1];
    n.heading_rad = s.heading[k];
    n.speed_m_s = s.speed[k];
    const int j = std::min(p.num_bias - 1, static_cast<int>(std::floor(k * p.dt / p.bias_dt)));
    n.gyro_bias_rad_s = s.gyro_bias[j];
    n.accel_bias_m_s2 = s.accel_bias[j] + ba_shift;
    n.stationary = p.stationary[k];
    result->stationary_knots += p.stationary[k];
  }
  Calibration& c = result->calibration;
  const double det = s.soft_h[0] * s.soft_h[2] - s.soft_h[1] * s.soft_h[1];
  const double kscale = std::sqrt(std::max(1e-12, det));
  std::vector<FieldResidualSample> field(K);
  {
    double road = 0;
    for (int k = 0; k < K; ++k) {
      if (k > 0) road += 0.5 * (std::fabs(s.speed[k - 1]) + std::fabs(s.speed[k])) * p.dt;
      FieldResidualSample& f = field[k];
      f.distance_m = road;
      f.heading_rad = s.heading[k];
      f.speed_m_s = s.speed[k];
      f.used = p.mag_ok[k];
      SmootherKnot& n = result->knots[k];
      n.mag_used = p.mag_ok[k];
      if (!p.mag_measured[k]) {
        f.along_gauss = f.across_gauss = kNaN;
        continue;
      }
      // Turned from the body axes to magnetic north and east of it.
      const Eigen::Vector2d e = KnotFieldResidual(p, s, k);
      const double mh = s.heading[k] - s.heading_offset;
      n.field_along_gauss = f.along_gauss = e.dot(Eigen::Vector2d(std::cos(mh), -std::sin(mh)));
      n.field_across_gauss = f.across_gauss = e.dot(Eigen::Vector2d(std::sin(mh), std::cos(mh)));
    }
  }
  result->field_residual = AnalyseFieldResidual(field);
  auto normalised = [](const std::array<double, 3>& h, const std::array<double, 3>& v) {
    Eigen::Matrix3d m;
    m << h[0], h[1], v[0], h[1], h[2], v[1], v[0], v[1], v[2];
    const double k = std::sqrt(std::max(1e-12, h[0] * h[2] - h[1] * h[1]));
    return Eigen::Matrix3d(m / k);
  };
  c.hard_iron_gauss = Eigen::Vector3d(s.hard_iron[0], s.hard_iron[1], s.hard_iron[2]);
  c.soft_iron = normalised(s.soft_h, s.soft_v);
  result->horizontal_field_gauss = 1.0 / kscale;
  c.heading_offset_deg = Wrap(s.heading_offset) / kDeg;
  c.velocity_scale = s.velocity_scale;
  c.x_c_m = s.x_c;
  c.gps_time_offset_s = s.time_offset;
  c.gps_antenna_x_m = s.antenna_x;
  c.gyro_bias_rad_s = std::accumulate(s.gyro_bias.begin(), s.gyro_bias.end(), 0.0) / p.num_bias;
  c.accel_bias_m_s2 =
      std::accumulate(s.accel_bias.begin(), s.accel_bias.end(), 0.0) / p.num_bias + ba_shift;
  result->lateral_bias_m_s2 = s.lateral_bias;
  result->accel_x_arm_m = *AccelXArm(s, o.accel_x_arm_is_x_c);

  Calibration& sg = result->sigma;
  sg.hard_iron_gauss.setConstant(kNaN);
  sg.soft_iron.setConstant(kNaN);
  sg.heading_offset_deg = sg.gyro_bias_rad_s = sg.accel_bias_m_s2 = sg.velocity_scale = sg.x_c_m =
      sg.gps_time_offset_s = sg.gps_antenna_x_m = kNaN;
  const auto t_cov = Clock::now();
  if (o.compute_covariance) {
    if (progress)
      progress({"covariance", result->iterations, result->final_cost, Seconds(t_start)});
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    co.num_threads = o.num_threads;
    co.apply_loss_function = true;
    ceres::Covariance cov(co);
    std::vector<const double*> globals = {s.hard_iron.data(), s.soft_h.data(),   s.soft_v.data(),
                                          &s.heading_offset,  &s.velocity_scale, &s.x_c,
                                          &s.lateral_bias};
    if (o.estimate_time_offset) globals.push_back(&s.time_offset);
    if (o.estimate_antenna_arm) globals.push_back(&s.antenna_x);
    if (!o.accel_x_arm_is_x_c) globals.push_back(&s.accel_x_arm);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (size_t a = 0; a < globals.size(); ++a) pairs.emplace_back(globals[a], globals[a]);
    pairs.emplace_back(s.soft_h.data(), s.soft_v.data());
    // A few bias knots: the mean's sigma is at most about theirs (neighbours correlate).
    std::vector<int> sample_j;
    for (int q = 1; q <= 5; ++q) sample_j.push_back(std::min(p.num_bias - 1, q * p.num_bias / 6));
    for (int j : sample_j) {
      pairs.emplace_back(&s.gyro_bias[j], &s.gyro_bias[j]);
      pairs.emplace_back(&s.accel_bias[j], &s.accel_bias[j]);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    if (cov.Compute(pairs, built.problem.get())) {
      auto var1 = [&](const double* b) {
        double v = kNaN;
        cov.GetCovarianceBlock(b, b, &v);
        return v;
      };
      Eigen::Matrix3d hb;
      cov.GetCovarianceBlock(s.hard_iron.data(), s.hard_iron.data(), hb.data());
      for (int i = 0; i < 3; ++i) sg.hard_iron_gauss[i] = Sqrt0(hb(i, i));
      // Soft iron: propagate the 6x6 covariance of (soft_h, soft_v) through the normalisation.
      Eigen::Matrix<double, 6, 6> c6 = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix3d hh, vv, hv;
      cov.GetCovarianceBlock(s.soft_h.data(), s.soft_h.data(), hh.data());
      cov.GetCovarianceBlock(s.soft_v.data(), s.soft_v.data(), vv.data());
      cov.GetCovarianceBlock(s.soft_h.data(), s.soft_v.data(), hv.data());
      // Ceres returns row-major blocks; the maps above are column-major: transpose.
      hh.transposeInPlace();
      vv.transposeInPlace();
      hv.transposeInPlace();
      c6.block<3, 3>(0, 0) = hh;
      c6.block<3, 3>(3, 3) = vv;
      c6.block<3, 3>(0, 3) = hv;
      c6.block<3, 3>(3, 0) = hv.transpose();
      Eigen::Matrix<double, 9, 6> jac;
      const Eigen::Matrix3d s0 = normalised(s.soft_h, s.soft_v);
      for (int q = 0; q < 6; ++q) {
        std::array<double, 3> h = s.soft_h, v = s.soft_v;
        const double step = 1e-6 * std::max(1.0, kscale);
        (q < 3 ? h[q] : v[q - 3]) += step;
        const Eigen::Matrix3d d = (normalised(h, v) - s0) / step;
        for (int r = 0; r < 3; ++r)
          for (int cc = 0; cc < 3; ++cc) jac(r * 3 + cc, q) = d(r, cc);
      }
      const Eigen::Matrix<double, 9, 9> c9 = jac * c6 * jac.transpose();
      for (int r = 0; r < 3; ++r)
        for (int cc = 0; cc < 3; ++cc) sg.soft_iron(r, cc) = Sqrt0(c9(r * 3 + cc, r * 3 + cc));
      sg.heading_offset_deg = Sqrt0(var1(&s.heading_offset)) / kDeg;
      sg.velocity_scale = Sqrt0(var1(&s.velocity_scale));
      sg.x_c_m = Sqrt0(var1(&s.x_c));
      result->lateral_bias_sigma_m_s2 = Sqrt0(var1(&s.lateral_bias));
      result->accel_x_arm_sigma_m = Sqrt0(var1(AccelXArm(s, o.accel_x_arm_is_x_c)));
      sg.gps_time_offset_s = o.estimate_time_offset ? Sqrt0(var1(&s.time_offset)) : 0.0;
      sg.gps_antenna_x_m = o.estimate_antenna_arm ? Sqrt0(var1(&s.antenna_x)) : 0.0;
      double vg = 0, va = 0;
      for (int j : sample_j) {
        vg += var1(&s.gyro_bias[j]);
        va += var1(&s.accel_bias[j]);
      }
      sg.gyro_bias_rad_s = Sqrt0(vg / sample_j.size());
      // The level b_a is relative to: the gyro's, to the correction's sigma, else the IMU's
      // own pitch, with its unknown bias (times g).
      const double pitch_term = !o.use_imu_attitude ? 0.0
                                : ba_levelled       ? kGravity * p.tilt.sigma_pitch_rad
                                                    : kGravity * o.attitude_bias_sigma_deg * kDeg;
      sg.accel_bias_m_s2 = Sqrt0(va / sample_j.size() + pitch_term * pitch_term);
      result->sigma_method =
          "ceres::Covariance (SPARSE_QR) of the global blocks at the solution, robust weights "
          "applied; formal, from the white-noise model";
      const double d_arm = result->accel_x_arm_m - s.x_c;
      if (!o.accel_x_arm_is_x_c &&
          std::abs(d_arm) > 3.0 * std::hypot(result->accel_x_arm_sigma_m, sg.x_c_m))
        result->notes.push_back(Printf(
            "accel x: its turn term (omega^2) has an arm of %.2f +- %.2f m against x_c %.2f +- "
            "%.2f m from the lateral factor: accel x sees turns through more than the rigid "
            "planar car (rear-axle slip and pitch in turns, perhaps); x_c is the lateral "
            "factor's",
            result->accel_x_arm_m, result->accel_x_arm_sigma_m, s.x_c, sg.x_c_m));
    } else {
      result->notes.push_back("covariance: the problem is rank deficient at the solution");
    }
  }
  if (o.compute_trajectory_sigma) {
    std::vector<double*> blocks;
    for (int k = 0; k < K; ++k) {
      blocks.push_back(s.position[k].data());
      blocks.push_back(&s.heading[k]);
      blocks.push_back(&s.speed[k]);
    }
    const size_t traj_params = blocks.size() / 3 * 4;
    for (int j = 0; j < p.num_bias; ++j) {
      blocks.push_back(&s.gyro_bias[j]);
      blocks.push_back(&s.accel_bias[j]);
    }
    for (auto& w : s.wander) blocks.push_back(w.data());
    for (double* b : {s.hard_iron.data(), s.soft_h.data(), &s.heading_offset, &s.velocity_scale,
                      &s.x_c, &s.lateral_bias})
      blocks.push_back(b);
    if (o.estimate_vertical_iron) blocks.push_back(s.soft_v.data());
    if (o.estimate_time_offset) blocks.push_back(&s.time_offset);
    if (o.estimate_antenna_arm) blocks.push_back(&s.antenna_x);
    if (!o.accel_x_arm_is_x_c) blocks.push_back(&s.accel_x_arm);
    std::vector<double> var;
    // The hard iron block with a subset manifold has a constant column: skip the inversion then.
    if (o.estimate_vertical_iron && MarginalVariances(*built.problem, blocks, &var) &&
        var.size() >= traj_params) {
      for (int k = 0; k < K; ++k) {
        SmootherKnot& n = result->knots[k];
        n.sigma_east_m = Sqrt0(var[4 * k]);
        n.sigma_north_m = Sqrt0(var[4 * k + 1]);
        n.sigma_heading_rad = Sqrt0(var[4 * k + 2]);
        n.sigma_speed_m_s = Sqrt0(var[4 * k + 3]);
      }
    }
  }
  result->covariance_s = Seconds(t_cov);
  result->wall_s = Seconds(t_start);
  return Status::Ok();
}

Trajectory SmootherTrajectory(const SmootherResult& r) {
  Trajectory t;
  t.extra_columns = {"sigma_east_m",    "sigma_north_m",     "sigma_heading_deg",
                     "sigma_speed_m_s", "gyro_bias_rad_s",   "accel_bias_m_s2",
                     "stationary",      "field_along_gauss", "field_across_gauss",
                     "mag_used"};
  t.rows.reserve(r.knots.size());
  for (const SmootherKnot& k : r.knots) {
    TrajectoryRow row;
    row.time_s = k.t_s;
    const Eigen::Vector3d g = r.frame.ToGeodetic(Eigen::Vector3d(k.east_m, k.north_m, 0.0));
    row.lat_deg = g.x();
    row.lon_deg = g.y();
    row.east_m = k.east_m;
    row.north_m = k.north_m;
    row.heading_deg = k.heading_rad / kDeg;
    row.speed_m_s = k.speed_m_s;
    row.extra = {k.sigma_east_m,           k.sigma_north_m,     k.sigma_heading_rad / kDeg,
                 k.sigma_speed_m_s,        k.gyro_bias_rad_s,   k.accel_bias_m_s2,
                 k.stationary ? 1.0 : 0.0, k.field_along_gauss, k.field_across_gauss,
                 k.mag_used ? 1.0 : 0.0};
    t.rows.push_back(row);
  }
  return t;
}

namespace {
// Index i and fraction f with t between knots i and i+1 (clamped).
void KnotBracket(const SmootherResult& r, double t_s, size_t* i, double* f) {
  const auto& k = r.knots;
  if (k.size() < 2 || t_s <= k.front().t_s) {
    *i = 0;
    *f = 0;
    return;
  }
  if (t_s >= k.back().t_s) {
    *i = k.size() - 2;
    *f = 1;
    return;
  }
  const double dt = k[1].t_s - k[0].t_s;
  *i = std::min(k.size() - 2, static_cast<size_t>((t_s - k.front().t_s) / dt));
  *f = (t_s - k[*i].t_s) / dt;
}
}  // namespace

Eigen::Vector2d PositionAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  const auto& a = r.knots[i];
  const auto& b = r.knots[i + 1];
  return Eigen::Vector2d(a.east_m + f * (b.east_m - a.east_m),
                         a.north_m + f * (b.north_m - a.north_m));
}

double HeadingAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  return r.knots[i].heading_rad + f * (r.knots[i + 1].heading_rad - r.knots[i].heading_rad);
}

Eigen::Vector2d AntennaPositionAt(const SmootherResult& r, double t_s) {
  const double h = HeadingAt(r, t_s);
  return PositionAt(r, t_s) +
         r.calibration.gps_antenna_x_m * Eigen::Vector2d(std::sin(h), std::cos(h));
}

double MagnetometerKnotVariance(const SmootherOptions& o, double speed_m_s, double dt_s) {
  const double speed = std::max(o.mag_min_speed_m_s, std::abs(speed_m_s));
  return o.mag_sigma_1s_rad * o.mag_sigma_1s_rad / dt_s *
         std::max(1.0, o.mag_reference_speed_m_s / speed);
}

double SpeedAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  return r.knots[i].speed_m_s + f * (r.knots[i + 1].speed_m_s - r.knots[i].speed_m_s);
}

bool GpsLongitudeLooksFlipped(const Drive& drive) {
  Prepared p;
  return Prepare(drive, SmootherOptions(), &p).message() == "mirrored";
}

double ReturnToStartError(const SmootherResult& r) {
  if (r.knots.empty()) return kNaN;
  return std::hypot(r.knots.back().east_m - r.knots.front().east_m,
                    r.knots.back().north_m - r.knots.front().north_m);
}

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
    const double end = first + i * o.period_s;
    if (end > last - o.margin_s) break;
    w.emplace_back(end - o.length_s, end);
  }
  return w;
}

Status EvaluateOutages(const Drive& drive, const SmootherOptions& options,
                       const SmootherPrior* prior, const SmootherInitialValues* initial,
                       const OutageOptions& outage, const DeadReckoningTrack& dr,
                       const SmootherProgressCallback& progress, OutageResult* result) {
  *result = OutageResult{};
  SmootherOptions o = options;
  o.gps_excluded_s = OutageWindows(drive, outage);
  if (o.gps_excluded_s.empty())
    return Status::Error("outage: the drive is too short for one " +
                         std::to_string(outage.length_s) + " s window every " +
                         std::to_string(outage.period_s) + " s");
  o.compute_trajectory_sigma = false;
  o.compute_covariance = false;
  Status st = RunSmoother(drive, o, prior, initial, progress, &result->solution);
  if (!st.ok()) return st;
  const SmootherResult& sol = result->solution;
  Drive flipped_copy;
  const Drive* fixes_from = &drive;
  if (sol.gps_longitude_flipped) {
    flipped_copy.gps = drive.gps;
    for (GpsFix& f : flipped_copy.gps) f.lon_deg = -f.lon_deg;
    fixes_from = &flipped_copy;
  }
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
  double sum2 = 0, dsum2 = 0, pct = 0, dpct = 0;
  size_t n = 0, dn = 0, nw = 0, dnw = 0;
  result->max_m = 0;
  result->dr_max_m = 0;
  for (const auto& w : o.gps_excluded_s) {
    OutageWindow ow;
    ow.start_s = w.first;
    ow.end_s = w.second;
    double s2 = 0, ds2 = 0, mx = 0, dmx = 0;
    size_t dcount = 0;
    Eigen::Vector2d prev = Eigen::Vector2d::Constant(kNaN);
    const Eigen::Vector2d start = AntennaPositionAt(sol, w.first - tau);
    Eigen::Vector2d dr0;
    const bool have_dr = dr_at(w.first - tau, &dr0);
    for (const GpsFix& f : fixes_from->gps) {
      if (!std::isfinite(f.t_s) || f.t_s < w.first || f.t_s > w.second) continue;
      const Eigen::Vector2d z = frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
      if (std::isfinite(prev.x())) ow.distance_m += (z - prev).norm();
      prev = z;
      const double e = (AntennaPositionAt(sol, f.t_s - tau) - z).norm();
      s2 += e * e;
      mx = std::max(mx, e);
      ++ow.fixes;
      Eigen::Vector2d d;
      if (have_dr && dr_at(f.t_s - tau, &d)) {
        const double de = (start + (d - dr0) - z).norm();
        ds2 += de * de;
        dmx = std::max(dmx, de);
        ++dcount;
      }
    }
    if (ow.fixes == 0) continue;
    ow.rms_m = std::sqrt(s2 / ow.fixes);
    ow.max_m = mx;
    ow.percent_of_distance = ow.distance_m > 1 ? 100.0 * mx / ow.distance_m : kNaN;
    sum2 += s2;
    n += ow.fixes;
    result->max_m = std::max(result->max_m, mx);
    if (std::isfinite(ow.percent_of_distance)) {
      pct += ow.percent_of_distance;
      ++nw;
    }
    if (dcount > 0) {
      ow.dr_rms_m = std::sqrt(ds2 / dcount);
      ow.dr_max_m = dmx;
      ow.dr_percent_of_distance = ow.distance_m > 1 ? 100.0 * dmx / ow.distance_m : kNaN;
      dsum2 += ds2;
      dn += dcount;
      result->dr_max_m = std::max(result->dr_max_m, dmx);
      if (std::isfinite(ow.dr_percent_of_distance)) {
        dpct += ow.dr_percent_of_distance;
        ++dnw;
      }
    }
    result->windows.push_back(ow);
  }
  if (n > 0) result->rms_m = std::sqrt(sum2 / n);
  if (nw > 0) result->mean_percent = pct / nw;
  if (dn > 0) {
    result->dr_rms_m = std::sqrt(dsum2 / dn);
    if (dnw > 0) result->dr_mean_percent = dpct / dnw;
  } else {
    result->dr_max_m = kNaN;
  }
  return Status::Ok();
}

}  // namespace navfuse
