#include "estimator/classical/baseline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "estimator/classical/mag_calibration.h"
#include "estimator/classical/series.h"

namespace navfuse {

double MagneticHeading(const Eigen::Vector3d& mag_gauss, double roll_rad, double pitch_rad,
                       const Calibration& cal, double* horizontal_gauss) {
  Eigen::Vector3d c = cal.soft_iron * (mag_gauss - cal.hard_iron_gauss);
  Eigen::Vector3d h = LevelRotation(roll_rad, pitch_rad) * c;
  if (horizontal_gauss) *horizontal_gauss = h.head<2>().norm();
  return std::atan2(-h.y(), h.x());
}

std::vector<double> ComplementaryFilter(const std::vector<double>& t_s,
                                        const std::vector<double>& rate_rad_s,
                                        const std::vector<double>& mag_heading_rad,
                                        double crossover_hz) {
  const size_t n = t_s.size();
  std::vector<double> out(n, kNaN);
  if (n == 0) return out;
  const double tau = 1.0 / (2 * kPi * crossover_hz);
  // Start: circular mean of (mag - integrated rate) over the first tau (at least 10 s), so
  // that a long time constant does not carry a start transient through the drive.
  double integ = 0, s = 0, c = 0;
  for (size_t k = 0; k < n; ++k) {
    if (k > 0) integ += 0.5 * (rate_rad_s[k - 1] + rate_rad_s[k]) * (t_s[k] - t_s[k - 1]);
    if (t_s[k] - t_s[0] > std::max(tau, 10.0) && (s != 0 || c != 0)) break;
    if (std::isfinite(mag_heading_rad[k])) {
      s += std::sin(mag_heading_rad[k] - integ);
      c += std::cos(mag_heading_rad[k] - integ);
    }
  }
  double psi = (s != 0 || c != 0) ? std::atan2(s, c) : 0.0;
  out[0] = WrapAngle(psi);
  for (size_t k = 1; k < n; ++k) {
    double dt = t_s[k] - t_s[k - 1];
    psi += 0.5 * (rate_rad_s[k - 1] + rate_rad_s[k]) * dt;
    if (std::isfinite(mag_heading_rad[k])) {
      double gain = dt / (tau + dt);
      psi += gain * WrapAngle(mag_heading_rad[k] - psi);
    }
    psi = WrapAngle(psi);
    out[k] = psi;
  }
  return out;
}

GpsSeries MakeGpsSeries(const std::vector<GpsFix>& fixes, const LocalFrame& frame,
                        double max_gap_s) {
  GpsSeries g;
  for (const GpsFix& f : fixes) {
    if (!std::isfinite(f.lat_deg) || !std::isfinite(f.lon_deg) || !std::isfinite(f.t_s)) continue;
    Eigen::Vector3d enu = frame.ToEnu(f.lat_deg, f.lon_deg, 0.0);
    g.t_s.push_back(f.t_s);
    g.east_m.push_back(enu.x());
    g.north_m.push_back(enu.y());
    g.lat_deg.push_back(f.lat_deg);
    g.lon_deg.push_back(f.lon_deg);
    g.speed_m_s.push_back(f.has_speed() ? f.speed_m_s : kNaN);
    g.course_rad.push_back(f.has_course() ? WrapAngle(f.course_deg * kDeg) : kNaN);
    g.from_rmc.push_back(f.has_speed() ? 1 : 0);
  }
  const size_t n = g.t_s.size();
  for (size_t i = 0; i < n; ++i) {
    if (g.from_rmc[i]) continue;
    // Central difference where both neighbours are close, else one-sided.
    size_t a = (i > 0 && g.t_s[i] - g.t_s[i - 1] < max_gap_s) ? i - 1 : i;
    size_t b = (i + 1 < n && g.t_s[i + 1] - g.t_s[i] < max_gap_s) ? i + 1 : i;
    if (a == b) continue;
    double dt = g.t_s[b] - g.t_s[a];
    if (!(dt > 0)) continue;
    double de = g.east_m[b] - g.east_m[a], dn = g.north_m[b] - g.north_m[a];
    g.speed_m_s[i] = std::hypot(de, dn) / dt;
    if (std::hypot(de, dn) > 0.3) g.course_rad[i] = std::atan2(de, dn);
  }
  return g;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The uniform grid RunBaseline works on, and what its steps hand on beyond the result.
struct Grid {
  double rate = 0, dt = 0, t0 = 0;
  size_t n = 0;
  std::vector<Eigen::Vector3d> mag;  // magnetometer on the grid, gauss
  std::vector<double> gyro_y;        // gyro y on the grid, rad/s
};

// Roll and pitch per IMU sample: the IMU's own (shifted to the gyro's if asked), or from the
// specific force smoothed over 1 s where the recording has no attitude.
void SampleAttitude(const std::vector<ImuSample>& imu, const FilterOptions& options, double rate,
                    std::vector<double>* roll_raw, std::vector<double>* pitch_raw,
                    BaselineResult* out) {
  roll_raw->resize(imu.size());
  pitch_raw->resize(imu.size());
  bool have_attitude = true;
  TiltCorrection tilt;
  if (options.level_from_gyro) {
    tilt = EstimateTiltCorrection(imu);
    out->notes.push_back(tilt.note);
  }
  for (size_t i = 0; i < imu.size(); ++i) {
    SampleTilt(imu[i], tilt, &(*roll_raw)[i], &(*pitch_raw)[i]);
    have_attitude = have_attitude && std::isfinite(imu[i].roll_rad);
  }
  if (!have_attitude) {
    // Tilt from the specific force: smooth away vibration.
    size_t half = static_cast<size_t>(0.5 * rate);
    *roll_raw = MovingAverage(*roll_raw, half);
    *pitch_raw = MovingAverage(*pitch_raw, half);
    out->notes.push_back("no VN-100 attitude: roll/pitch from the accelerometer (1 s average)");
  }
}

// Step 1. Uniform grid; stamps jitter, and a constant step keeps the filters simple.
Status ResampleImu(const std::vector<ImuSample>& imu, const FilterOptions& options, Grid* g,
                   BaselineResult* out) {
  std::vector<double> t_raw(imu.size()), dts;
  for (size_t i = 0; i < imu.size(); ++i) {
    t_raw[i] = imu[i].t_s;
    if (i && t_raw[i] > t_raw[i - 1]) dts.push_back(t_raw[i] - t_raw[i - 1]);
  }
  double rate = options.sample_rate_hz;
  if (!(rate > 0)) rate = 1.0 / Median(dts);
  if (!(rate > 0) || !std::isfinite(rate)) return Status::Error("IMU time stamps do not increase");
  out->sample_rate_hz = rate;
  const double dt = 1.0 / rate;
  const double t0 = t_raw.front(), t1 = t_raw.back();
  const size_t n = static_cast<size_t>(std::floor((t1 - t0) / dt)) + 1;
  g->rate = rate;
  g->dt = dt;
  g->t0 = t0;
  g->n = n;
  BaselineSeries& s = out->series;
  std::vector<double> roll_raw, pitch_raw;
  SampleAttitude(imu, options, rate, &roll_raw, &pitch_raw, out);
  s.t_s.resize(n);
  std::vector<Eigen::Vector3d>& mag = g->mag;
  mag.resize(n);
  s.roll_rad.resize(n);
  s.pitch_rad.resize(n);
  s.gyro_z_rad_s.resize(n);
  s.accel_x_m_s2.resize(n);
  s.accel_y_m_s2.resize(n);
  s.vn_yaw_rad.resize(n);
  std::vector<double>& gyro_y = g->gyro_y;
  gyro_y.resize(n);
  size_t j = 0;
  for (size_t k = 0; k < n; ++k) {
    double t = t0 + k * dt;
    while (j + 1 < imu.size() && t_raw[j + 1] <= t) ++j;
    size_t j1 = std::min(j + 1, imu.size() - 1);
    double span = t_raw[j1] - t_raw[j];
    double f = span > 0 ? std::clamp((t - t_raw[j]) / span, 0.0, 1.0) : 0.0;
    const ImuSample &a = imu[j], &b = imu[j1];
    auto lin = [f](double x, double y) { return x + f * (y - x); };
    s.t_s[k] = t;
    mag[k] = a.mag_gauss + f * (b.mag_gauss - a.mag_gauss);
    s.roll_rad[k] = lin(roll_raw[j], roll_raw[j1]);
    s.pitch_rad[k] = lin(pitch_raw[j], pitch_raw[j1]);
    s.gyro_z_rad_s[k] = lin(a.gyro_rad_s.z(), b.gyro_rad_s.z());
    gyro_y[k] = lin(a.gyro_rad_s.y(), b.gyro_rad_s.y());
    s.accel_x_m_s2[k] = lin(a.accel_m_s2.x(), b.accel_m_s2.x());
    s.accel_y_m_s2[k] = lin(a.accel_m_s2.y(), b.accel_m_s2.y());
    s.vn_yaw_rad[k] = (a.has_attitude() && b.has_attitude())
                          ? WrapAngle(a.yaw_rad + f * WrapAngle(b.yaw_rad - a.yaw_rad))
                          : kNaN;
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(s.gyro_z_rad_s[k])) s.gyro_z_rad_s[k] = 0;
    if (!std::isfinite(gyro_y[k])) gyro_y[k] = 0;
    if (!std::isfinite(s.accel_x_m_s2[k])) s.accel_x_m_s2[k] = 0;
    if (!std::isfinite(s.accel_y_m_s2[k])) s.accel_y_m_s2[k] = 0;
  }
  return Status::Ok();
}

// Step 2. GPS in the local frame (origin: first fix), and its speed on the grid.
void GpsOnGrid(const Drive& drive, const FilterOptions& options, BaselineResult* out) {
  BaselineSeries& s = out->series;
  const size_t n = s.t_s.size();
  out->has_gps = !drive.gps.empty();
  if (out->has_gps) {
    const GpsFix& f0 = drive.gps.front();
    out->frame = LocalFrame(f0.lat_deg, f0.lon_deg, std::isfinite(f0.alt_m) ? f0.alt_m : 0.0);
    out->gps = MakeGpsSeries(drive.gps, out->frame, options.max_gps_gap_s);
    if (out->gps.t_s.size() < 2) out->has_gps = false;
  }
  if (!out->has_gps) out->notes.push_back("no GPS: no course metrics, D and dead reckoning start");
  const GpsSeries& gps = out->gps;
  s.speed_gps_m_s.assign(n, kNaN);
  if (out->has_gps) {
    for (size_t k = 0; k < n; ++k) {
      double t = s.t_s[k];
      if (t < gps.t_s.front() || t > gps.t_s.back()) continue;
      size_t i = Bracket(gps.t_s, t);
      size_t i1 = std::min(i + 1, gps.t_s.size() - 1);
      if (gps.t_s[i1] - gps.t_s[i] > 2 * options.max_gps_gap_s) continue;
      double a = gps.speed_m_s[i], b = gps.speed_m_s[i1];
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      double f = gps.t_s[i1] > gps.t_s[i] ? (t - gps.t_s[i]) / (gps.t_s[i1] - gps.t_s[i]) : 0;
      s.speed_gps_m_s[k] = a + f * (b - a);
    }
  }
}

// Step 3. Stationary: gyro and accel quiet (and GPS slow where it covers), for long enough.
std::vector<Run> FindStops(const FilterOptions& options, const Grid& g, BaselineResult* out) {
  BaselineSeries& s = out->series;
  const size_t n = g.n;
  const double rate = g.rate, dt = g.dt;
  // At least 2 samples either side: a 1 Hz IMU's window is then 5 s rather than 3 samples.
  size_t whalf = std::max<size_t>(2, static_cast<size_t>(options.stationary_window_s * rate / 2));
  std::vector<double> wm = MovingAverage(s.gyro_z_rad_s, whalf);
  std::vector<double> wsd = MovingStd(s.gyro_z_rad_s, whalf);
  std::vector<double> asd = MovingStd(s.accel_x_m_s2, whalf);
  // Some IMUs shake more at idle than on the road (shrirag10: accel x std 0.3-0.6 m/s^2 while
  // standing): where GPS says the car stands, let that IMU's own idle level set the bound.
  double accel_std_limit = options.stationary_accel_std_m_s2;
  {
    std::vector<double> idle;
    for (size_t k = 0; k < n; ++k)
      if (s.speed_gps_m_s[k] < options.idle_gps_speed_m_s &&
          std::abs(wm[k]) < options.stationary_gyro_rad_s)
        idle.push_back(asd[k]);
    if (idle.size() > 10 * rate) {
      double m = Median(idle);
      if (2 * m > accel_std_limit) {
        accel_std_limit = 2 * m;
        out->notes.push_back("idle vibration: stationary accel-x std bound raised to " +
                             std::to_string(accel_std_limit) + " m/s^2");
      }
    }
  }
  s.stationary.assign(n, 0);
  for (size_t k = 0; k < n; ++k) {
    bool still = std::abs(wm[k]) < options.stationary_gyro_rad_s &&
                 wsd[k] < options.stationary_gyro_std_rad_s && asd[k] < accel_std_limit;
    if (std::isfinite(s.speed_gps_m_s[k]))
      still = still && s.speed_gps_m_s[k] < options.stationary_gps_speed_m_s;
    s.stationary[k] = still ? 1 : 0;
  }
  for (const Run& r : Runs(s.stationary)) {
    if ((r.end - r.begin) * dt < options.min_stationary_s) {
      for (size_t k = r.begin; k < r.end; ++k) s.stationary[k] = 0;
    }
  }
  std::vector<Run> stops = Runs(s.stationary);
  out->stops = stops.size();
  if (stops.empty()) out->notes.push_back("no stops found: gyro and accel biases left at zero");
  return stops;
}

// Step 4. Biases from the stops, interpolated between them; returns the de-biased heading
// rate (0 at stops).
std::vector<double> HeadingRate(const FilterOptions& options, const Grid& g,
                                const std::vector<Run>& stops, BaselineSeries* series) {
  BaselineSeries& s = *series;
  const size_t n = g.n;
  const double dt = g.dt;
  const std::vector<double>& gyro_y = g.gyro_y;
  std::vector<Run> bias_stops;
  for (const Run& r : stops)
    if ((r.end - r.begin) * dt >= options.min_bias_stop_s) bias_stops.push_back(r);
  s.gyro_bias_rad_s = StopInterpolated(s.t_s, s.gyro_z_rad_s, bias_stops);
  s.accel_bias_m_s2 = StopInterpolated(s.t_s, s.accel_x_m_s2, bias_stops);
  // Heading rate from the de-biased body rates and the tilt (Euler kinematics, z down):
  // psi_dot = (q sin(phi) + r cos(phi)) / cos(theta). Gyro z alone is short by cos(theta)
  // cos(phi): 0.5% on an IMU pitched 5.7 deg, i.e. 1.8 deg per full turn of heading.
  std::vector<double> bias_y;
  if (options.tilt_compensated_rate) {
    bias_y = StopInterpolated(s.t_s, gyro_y, bias_stops);
  }
  std::vector<double> rate_corr(n);
  for (size_t k = 0; k < n; ++k) {
    double r = s.gyro_z_rad_s[k] - s.gyro_bias_rad_s[k];
    if (options.tilt_compensated_rate) {
      double q = gyro_y[k] - bias_y[k];
      r = (q * std::sin(s.roll_rad[k]) + r * std::cos(s.roll_rad[k])) / std::cos(s.pitch_rad[k]);
    }
    rate_corr[k] = s.stationary[k] ? 0.0 : r;
  }
  return rate_corr;
}

// Step 5a. Magnetometer headings (magnetic), raw and calibrated.
void MagneticHeadings(const Grid& g, const Calibration& mag_cal, BaselineSeries* series) {
  BaselineSeries& s = *series;
  const size_t n = g.n;
  const std::vector<Eigen::Vector3d>& mag = g.mag;
  Calibration identity;
  s.mag_heading_raw_rad.resize(n);
  s.mag_heading_cal_rad.resize(n);
  s.mag_field_cal_gauss.resize(n);
  for (size_t k = 0; k < n; ++k) {
    if (!mag[k].allFinite()) {
      s.mag_heading_raw_rad[k] = s.mag_heading_cal_rad[k] = s.mag_field_cal_gauss[k] = kNaN;
      continue;
    }
    s.mag_heading_raw_rad[k] = MagneticHeading(mag[k], s.roll_rad[k], s.pitch_rad[k], identity);
    s.mag_heading_cal_rad[k] =
        MagneticHeading(mag[k], s.roll_rad[k], s.pitch_rad[k], mag_cal, &s.mag_field_cal_gauss[k]);
  }
}

// Step 5b. D from GPS course against the filter's magnetic heading cf_mag (or the option).
void HeadingOffset(const FilterOptions& options, const Grid& g,
                   const std::vector<double>& rate_corr, const std::vector<double>& cf_mag,
                   BaselineResult* out, double* d_rad_out, double* d_sigma_out) {
  const BaselineSeries& s = out->series;
  const GpsSeries& gps = out->gps;
  const double rate = g.rate;
  double d_rad = 0, d_sigma = kNaN;
  if (std::isfinite(options.heading_offset_deg)) {
    d_rad = options.heading_offset_deg * kDeg;
    out->heading_offset_source = "option";
  } else if (out->has_gps) {
    // Only fixes on straight road: in a turn the course lags by the GPS latency (0.2 s x
    // 0.25 rad/s = 3 deg on the circles, all of one sign) and the antenna slips sideways. A drive
    // that never runs straight falls back to every moving fix.
    size_t rhalf = std::max<size_t>(1, static_cast<size_t>(rate));
    std::vector<double> rate_smooth = MovingAverage(rate_corr, rhalf);
    std::vector<double> diffs;
    bool diffs_straight = true;
    for (double max_rate : {options.offset_max_yaw_rate_rad_s, kInf}) {
      for (size_t i = 0; i < gps.t_s.size(); ++i) {
        if (!(gps.speed_m_s[i] > options.min_course_speed_m_s) || !std::isfinite(gps.course_rad[i]))
          continue;
        double w = InterpLinear(s.t_s, rate_smooth, gps.t_s[i]);
        if (std::abs(w) > max_rate) continue;
        double h = InterpAngle(s.t_s, cf_mag, gps.t_s[i]);
        if (std::isfinite(h)) diffs.push_back(WrapAngle(gps.course_rad[i] - h));
      }
      diffs_straight = !std::isinf(max_rate);
      if (diffs.size() >= 10 || std::isinf(max_rate)) break;
      diffs.clear();
    }
    if (!diffs.empty()) {
      d_rad = CircularMean(diffs);
      double sum2 = 0;
      for (double x : diffs) sum2 += std::pow(WrapAngle(x - d_rad), 2);
      // Heading errors stay correlated for about 30 s: count one independent value per 30 fixes.
      d_sigma = std::sqrt(sum2 / diffs.size()) / std::sqrt(std::max(1.0, diffs.size() / 30.0));
      out->heading_offset_source =
          "GPS course (circular mean over moving fixes" +
          std::string(diffs_straight ? " on straight road)" : "; the drive never runs straight)");
    } else {
      out->heading_offset_source = "none (GPS never faster than the course speed): 0";
    }
  } else {
    out->heading_offset_source = "none (no GPS): 0";
  }
  *d_rad_out = d_rad;
  *d_sigma_out = d_sigma;
}

// Step 5c. The headings with D applied, and the de-biased gyro integrated from the filter's
// start.
void TrueHeadings(const std::vector<double>& cf_mag, const std::vector<double>& rate_corr,
                  double d_rad, double dt, BaselineSeries* series) {
  BaselineSeries& s = *series;
  const size_t n = s.t_s.size();
  s.filter_heading_rad.resize(n);
  for (size_t k = 0; k < n; ++k) {
    s.filter_heading_rad[k] = WrapAngle(cf_mag[k] + d_rad);
    if (std::isfinite(s.mag_heading_raw_rad[k]))
      s.mag_heading_raw_rad[k] = WrapAngle(s.mag_heading_raw_rad[k] + d_rad);
    if (std::isfinite(s.mag_heading_cal_rad[k]))
      s.mag_heading_cal_rad[k] = WrapAngle(s.mag_heading_cal_rad[k] + d_rad);
  }
  s.gyro_heading_rad.resize(n);
  double psi = s.filter_heading_rad[0];
  for (size_t k = 0; k < n; ++k) {
    if (k) psi += 0.5 * (rate_corr[k - 1] + rate_corr[k]) * dt;
    s.gyro_heading_rad[k] = WrapAngle(psi);
  }
}

// Step 6. Forward speed from accel x: stop biases removed, zero at stops, drift ramped out.
void ForwardSpeed(const FilterOptions& options, const std::vector<Run>& stops, double dt,
                  BaselineSeries* series) {
  BaselineSeries& s = *series;
  const size_t n = s.t_s.size();
  s.speed_accel_m_s.assign(n, 0.0);
  double v = 0;
  for (size_t k = 1; k < n; ++k) {
    if (s.stationary[k]) {
      v = 0;
    } else {
      v += 0.5 *
           ((s.accel_x_m_s2[k - 1] - s.accel_bias_m_s2[k - 1]) +
            (s.accel_x_m_s2[k] - s.accel_bias_m_s2[k])) *
           dt;
    }
    s.speed_accel_m_s[k] = v;
  }
  if (options.remove_drift_between_stops) {
    for (size_t r = 0; r + 1 < stops.size(); ++r) {
      size_t a = stops[r].end, b = stops[r + 1].begin;  // moving in [a, b)
      if (b <= a + 1) continue;
      double v_end = s.speed_accel_m_s[b - 1];
      for (size_t k = a; k < b; ++k)
        s.speed_accel_m_s[k] -= v_end * static_cast<double>(k - a + 1) / (b - a);
    }
  }
  if (options.clamp_negative_speed) {
    for (double& x : s.speed_accel_m_s) x = std::max(0.0, x);
  }
}

// Step 7. Dead reckoning from the filter heading, aligned to GPS where the car starts moving.
void DeadReckon(const FilterOptions& options, const Grid& g, BaselineResult* out) {
  BaselineSeries& s = out->series;
  const GpsSeries& gps = out->gps;
  const size_t n = g.n;
  const double dt = g.dt, t0 = g.t0;
  s.dr_east_m.assign(n, kNaN);
  s.dr_north_m.assign(n, kNaN);
  s.dr_gps_east_m.assign(n, kNaN);
  s.dr_gps_north_m.assign(n, kNaN);
  double start_s = t0;
  if (out->has_gps) {
    start_s = std::max(t0, gps.t_s.front());
    for (size_t i = 0; i < gps.t_s.size(); ++i) {
      if (gps.t_s[i] >= t0 && gps.speed_m_s[i] > options.dr_start_speed_m_s) {
        start_s = i > 0 ? std::max(t0, gps.t_s[i - 1]) : gps.t_s[i];
        break;
      }
    }
  }
  size_t k0 = std::min(n - 1, static_cast<size_t>(std::ceil((start_s - t0) / dt)));
  double e0 = 0, n0 = 0;
  if (out->has_gps) {
    e0 = InterpLinear(gps.t_s, gps.east_m, s.t_s[k0]);
    n0 = InterpLinear(gps.t_s, gps.north_m, s.t_s[k0]);
    if (!std::isfinite(e0)) e0 = gps.east_m.front();
    if (!std::isfinite(n0)) n0 = gps.north_m.front();
  }
  double ea = e0, na = n0, eg = e0, ng = n0;
  for (size_t k = k0; k < n; ++k) {
    if (k > k0) {
      double h = s.filter_heading_rad[k - 1];
      double va = s.speed_accel_m_s[k - 1];
      double vg = std::isfinite(s.speed_gps_m_s[k - 1]) ? s.speed_gps_m_s[k - 1] : va;
      ea += va * dt * std::sin(h);
      na += va * dt * std::cos(h);
      eg += vg * dt * std::sin(h);
      ng += vg * dt * std::cos(h);
    }
    s.dr_east_m[k] = ea;
    s.dr_north_m[k] = na;
    s.dr_gps_east_m[k] = eg;
    s.dr_gps_north_m[k] = ng;
  }
  if (out->has_gps) {
    out->dr_accel = DeadReckoningErrorAgainstGps(s.t_s, s.dr_east_m, s.dr_north_m, gps, s.t_s[k0]);
    out->dr_gps_speed =
        DeadReckoningErrorAgainstGps(s.t_s, s.dr_gps_east_m, s.dr_gps_north_m, gps, s.t_s[k0]);
  }
}

// Step 8. Lateral check and x_c: a_y = omega V + omega_dot x_c (+ a constant for roll).
void LateralAndLeverArm(const FilterOptions& options, const Grid& g, BaselineResult* out) {
  BaselineSeries& s = out->series;
  const size_t n = g.n;
  const double rate = g.rate, dt = g.dt;
  size_t lhalf = std::max<size_t>(1, static_cast<size_t>(options.lateral_smoothing_s * rate / 2));
  std::vector<double> w_s = MovingAverage(s.gyro_z_rad_s, lhalf);
  for (size_t k = 0; k < n; ++k) w_s[k] -= s.gyro_bias_rad_s[k];
  s.accel_y_smooth_m_s2 = MovingAverage(s.accel_y_m_s2, lhalf);
  s.yaw_accel_rad_s2.assign(n, 0.0);
  for (size_t k = 1; k + 1 < n; ++k) s.yaw_accel_rad_s2[k] = (w_s[k + 1] - w_s[k - 1]) / (2 * dt);
  s.omega_v_m_s2.assign(n, kNaN);
  LateralCheck& lat = out->lateral;
  {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    size_t cnt = 0;
    // Binned (1 s) sums for x_c: y = a_y - omega V on [omega_dot, 1].
    size_t bin = std::max<size_t>(1, static_cast<size_t>(rate));
    Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
    Eigen::Vector2d aty = Eigen::Vector2d::Zero();
    std::vector<std::pair<double, double>> bins;  // (omega_dot mean, y mean)
    double bx = 0, by = 0;
    size_t bc = 0;
    double ratio_sum = 0;
    for (size_t k = 0; k < n; ++k) {
      double vg = s.speed_gps_m_s[k];
      if (!std::isfinite(vg)) continue;
      s.omega_v_m_s2[k] = w_s[k] * vg;
      if (vg < options.lateral_min_speed_m_s || s.stationary[k]) continue;
      double x = s.omega_v_m_s2[k], y = s.accel_y_smooth_m_s2[k];
      sx += x;
      sy += y;
      sxx += x * x;
      syy += y * y;
      sxy += x * y;
      ++cnt;
      double r = y - x;
      bx += s.yaw_accel_rad_s2[k];
      by += r;
      if (++bc == bin) {
        bins.push_back({bx / bc, by / bc});
        bx = by = 0;
        bc = 0;
      }
      if (std::abs(s.yaw_accel_rad_s2[k]) > options.x_c_min_yaw_accel_rad_s2) {
        ratio_sum += r / s.yaw_accel_rad_s2[k];
        ++lat.ratio_count;
      }
    }
    lat.count = cnt;
    if (cnt > 10) {
      double mx = sx / cnt, my = sy / cnt;
      double cxx = sxx / cnt - mx * mx, cyy = syy / cnt - my * my, cxy = sxy / cnt - mx * my;
      if (cxx > 0 && cyy > 0) {
        lat.correlation = cxy / std::sqrt(cxx * cyy);
        lat.gain = cxy / cxx;
      }
    }
    if (lat.ratio_count) lat.x_c_ratio_mean_m = ratio_sum / lat.ratio_count;
    if (bins.size() > 5) {
      for (const auto& [x, y] : bins) {
        Eigen::Vector2d a(x, 1.0);
        ata += a * a.transpose();
        aty += a * y;
      }
      Eigen::Vector2d p = ata.ldlt().solve(aty);
      double rss = 0;
      for (const auto& [x, y] : bins) rss += std::pow(y - p(0) * x - p(1), 2);
      double var = rss / (bins.size() - 2);
      Eigen::Matrix2d cov = ata.inverse() * var;
      if (std::isfinite(p(0)) && cov(0, 0) > 0) {
        lat.x_c_m = p(0);
        lat.x_c_sigma_m = std::sqrt(cov(0, 0));
      }
    }
  }
}

// Step 9a. Calibration keys and their sigmas.
void CalibrationKeys(const Calibration& mag_cal, double d_rad, double d_sigma,
                     BaselineResult* out) {
  const BaselineSeries& s = out->series;
  const LateralCheck& lat = out->lateral;
  const size_t n = s.t_s.size();
  out->calibration = mag_cal;
  out->calibration.heading_offset_deg = d_rad / kDeg;
  out->calibration.gyro_bias_rad_s =
      std::accumulate(s.gyro_bias_rad_s.begin(), s.gyro_bias_rad_s.end(), 0.0) / n;
  out->calibration.accel_bias_m_s2 =
      std::accumulate(s.accel_bias_m_s2.begin(), s.accel_bias_m_s2.end(), 0.0) / n;
  out->calibration.velocity_scale = 1.0;
  out->calibration.x_c_m = std::isfinite(lat.x_c_m) ? lat.x_c_m : 0.0;
  out->calibration.gps_time_offset_s = 0.0;
  out->sigma = Calibration();
  out->sigma.hard_iron_gauss.setConstant(kNaN);
  out->sigma.soft_iron.setConstant(kNaN);
  out->sigma.heading_offset_deg = d_sigma / kDeg;
  out->sigma.gyro_bias_rad_s = kNaN;
  out->sigma.accel_bias_m_s2 = kNaN;
  out->sigma.velocity_scale = kNaN;
  out->sigma.x_c_m = lat.x_c_sigma_m;
  out->sigma.gps_time_offset_s = kNaN;
}

// Step 9b. Metrics against GPS: heading errors, course turns against gyro turns, speed.
void GpsMetrics(const FilterOptions& options, BaselineResult* out) {
  const BaselineSeries& s = out->series;
  const GpsSeries& gps = out->gps;
  const double vmin = options.min_course_speed_m_s;
  for (const auto& [name, heading] : HeadingEstimates(s))
    out->heading_errors[name] = HeadingErrorAgainstCourse(s.t_s, *heading, gps, vmin);
  // Course changes against gyro turns, as a metric: about -1 would be a mirrored track, which
  // the jobs mend before the baseline runs (estimator/screening/handedness.h).
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 1; i + 1 < gps.t_s.size(); ++i) {
    if (!(gps.speed_m_s[i] > vmin) || !std::isfinite(gps.course_rad[i - 1]) ||
        !std::isfinite(gps.course_rad[i + 1]))
      continue;
    double dc = WrapAngle(gps.course_rad[i + 1] - gps.course_rad[i - 1]);
    double a = InterpAngle(s.t_s, s.gyro_heading_rad, gps.t_s[i - 1]);
    double b = InterpAngle(s.t_s, s.gyro_heading_rad, gps.t_s[i + 1]);
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    double dg = WrapAngle(b - a);
    sxy += dc * dg;
    sxx += dg * dg;
    syy += dc * dc;
  }
  if (sxx > 0 && syy > 0) out->course_turn_correlation = sxy / std::sqrt(sxx * syy);
  double sum2 = 0;
  size_t cnt = 0;
  for (size_t i = 0; i < gps.t_s.size(); ++i) {
    double va = InterpLinear(s.t_s, s.speed_accel_m_s, gps.t_s[i]);
    if (!std::isfinite(va) || !std::isfinite(gps.speed_m_s[i])) continue;
    sum2 += std::pow(va - gps.speed_m_s[i], 2);
    ++cnt;
  }
  if (cnt) out->velocity_rms_vs_gps_m_s = std::sqrt(sum2 / cnt);
}

}  // namespace

Status RunBaseline(const Drive& drive, const Calibration& mag_cal, const FilterOptions& options,
                   BaselineResult* result) {
  BaselineResult out;
  const auto& imu = drive.imu;
  if (imu.size() < 100) {
    return Status::Error("too few IMU samples for the filter (" + std::to_string(imu.size()) + ")");
  }
  if (!(options.crossover_hz > 0)) return Status::Error("crossover frequency must be > 0 Hz");
  Grid g;
  const Status st = ResampleImu(imu, options, &g, &out);
  if (!st.ok()) return st;
  GpsOnGrid(drive, options, &out);
  const std::vector<Run> stops = FindStops(options, g, &out);
  const std::vector<double> rate_corr = HeadingRate(options, g, stops, &out.series);
  MagneticHeadings(g, mag_cal, &out.series);
  const std::vector<double> cf_mag = ComplementaryFilter(
      out.series.t_s, rate_corr, out.series.mag_heading_cal_rad, options.crossover_hz);
  double d_rad = 0, d_sigma = kNaN;
  HeadingOffset(options, g, rate_corr, cf_mag, &out, &d_rad, &d_sigma);
  TrueHeadings(cf_mag, rate_corr, d_rad, g.dt, &out.series);
  ForwardSpeed(options, stops, g.dt, &out.series);
  DeadReckon(options, g, &out);
  LateralAndLeverArm(options, g, &out);
  CalibrationKeys(mag_cal, d_rad, d_sigma, &out);
  if (out.has_gps) GpsMetrics(options, &out);
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace navfuse
