#include "estimator/common/attitude.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "drivers/format.h"
#include "estimator/common/numeric.h"

namespace navfuse {

Eigen::Matrix3d LevelRotation(double roll_rad, double pitch_rad) {
  double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  return ry * rx;
}

void SampleTilt(const ImuSample& s, double* roll_rad, double* pitch_rad) {
  if (std::isfinite(s.roll_rad) && std::isfinite(s.pitch_rad)) {
    *roll_rad = s.roll_rad;
    *pitch_rad = s.pitch_rad;
    return;
  }
  const Eigen::Vector3d& f = s.accel_m_s2;
  if (f.allFinite() && f.norm() > 1.0) {
    // Specific force at rest: f = g [sin(pitch), -sin(roll) cos(pitch), -cos(roll) cos(pitch)].
    *roll_rad = std::atan2(-f.y(), -f.z());
    *pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
    return;
  }
  *roll_rad = 0;
  *pitch_rad = 0;
}

TiltCorrection EstimateTiltCorrection(const std::vector<ImuSample>& imu) {
  constexpr double kWindowS = 1.0;    // s
  constexpr double kMaxGapS = 0.2;    // a longer gap ends a window, s
  constexpr size_t kMinSamples = 8;   // per window
  constexpr size_t kEnd = 3;          // samples averaged at each end for the attitude change
  constexpr size_t kMinWindows = 60;  // for an estimate
  constexpr double kMaxSigma = 0.15 * kDeg;
  constexpr double kMaxShift = 3.0 * kDeg;
  TiltCorrection c;
  // Per window: the rates the gyro measured less those the attitude's Euler kinematics give
  // (roll rate - yaw rate sin(pitch), pitch rate cos(roll) + yaw rate sin(roll) cos(pitch)),
  // against what a tilt shift changes (-yaw rate cos(pitch), yaw rate cos(roll) cos(pitch)).
  std::vector<std::array<double, 4>> rows;  // x regressor, x residual, y regressor, y residual
  for (size_t i = 0; i < imu.size();) {
    size_t j = i + 1;
    while (j < imu.size() && imu[j].t_s - imu[i].t_s < kWindowS &&
           imu[j].t_s - imu[j - 1].t_s < kMaxGapS && imu[j].t_s > imu[j - 1].t_s)
      ++j;
    const size_t n = j - i;
    bool ok = n >= kMinSamples;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    double roll = 0, pitch = 0, r0 = 0, p0 = 0, r1 = 0, p1 = 0;
    for (size_t k = i; ok && k < j; ++k) {
      double r, p;
      SampleTilt(imu[k], &r, &p);
      ok = imu[k].gyro_rad_s.allFinite() && std::isfinite(r) && std::isfinite(p);
      w += imu[k].gyro_rad_s;
      roll += r;
      pitch += p;
      if (k < i + kEnd) r0 += r, p0 += p;
      if (k >= j - kEnd) r1 += r, p1 += p;
    }
    if (ok) {
      w /= n;
      roll /= n;
      pitch /= n;
      // End means sit kEnd - 1 samples inside the window: scale the span accordingly.
      const double span = (imu[j - 1].t_s - imu[i].t_s) * (n - kEnd) / (n - 1.0);
      const double roll_rate = (r1 - r0) / kEnd / span, pitch_rate = (p1 - p0) / kEnd / span;
      const double ex = roll_rate - w.z() * std::sin(pitch);
      const double ey = pitch_rate * std::cos(roll) + w.z() * std::sin(roll) * std::cos(pitch);
      rows.push_back({-w.z() * std::cos(pitch), w.x() - ex,
                      w.z() * std::cos(roll) * std::cos(pitch), w.y() - ey});
    }
    i = j;
  }
  if (rows.size() < kMinWindows) {
    c.note = "not levelled by the gyro: " + std::to_string(rows.size()) +
             " one-second windows with rates and attitude (" + std::to_string(kMinWindows) +
             " needed)";
    return c;
  }
  // Each axis: residual = gyro bias + regressor * shift, least squares with its standard error.
  auto fit = [&](int col, double* shift, double* sigma) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& r : rows) {
      sx += r[col];
      sy += r[col + 1];
      sxx += r[col] * r[col];
      sxy += r[col] * r[col + 1];
    }
    const double m = rows.size(), vx = sxx - sx * sx / m;
    if (!(vx > 0)) {
      *shift = 0;
      *sigma = kNaN;
      return;
    }
    *shift = (sxy - sx * sy / m) / vx;
    const double icpt = (sy - *shift * sx) / m;
    double rss = 0;
    for (const auto& r : rows) rss += std::pow(r[col + 1] - icpt - *shift * r[col], 2);
    *sigma = std::sqrt(rss / (m - 2) / vx);
  };
  fit(0, &c.pitch_rad, &c.sigma_pitch_rad);
  fit(2, &c.roll_rad, &c.sigma_roll_rad);
  const bool sure = c.sigma_pitch_rad < kMaxSigma && c.sigma_roll_rad < kMaxSigma;
  const bool sane = std::fabs(c.pitch_rad) < kMaxShift && std::fabs(c.roll_rad) < kMaxShift;
  const std::string what =
      Printf("roll %+.2f +- %.2f deg, ", c.roll_rad / kDeg, c.sigma_roll_rad / kDeg) +
      Printf("pitch %+.2f +- %.2f deg from ", c.pitch_rad / kDeg, c.sigma_pitch_rad / kDeg) +
      std::to_string(rows.size()) + " one-second windows";
  if (sure && sane) {
    c.applied = true;
    c.note = "levelled by the gyro: the IMU's roll/pitch shifted by " + what +
             " (the rates its Euler kinematics leave to a tilt)";
  } else {
    c.roll_rad = c.pitch_rad = 0;
    c.note = "not levelled by the gyro (" + what + (sure ? ": beyond 3 deg" : ": too uncertain") +
             "); the IMU's roll/pitch used";
  }
  return c;
}

void SampleTilt(const ImuSample& s, const TiltCorrection& c, double* roll_rad, double* pitch_rad) {
  SampleTilt(s, roll_rad, pitch_rad);
  if (c.applied) {
    *roll_rad += c.roll_rad;
    *pitch_rad += c.pitch_rad;
  }
}

namespace {
double GeomagneticLatitudeRad(double lat_deg, double lon_deg) {
  const double pole_lat = 80.7 * kDeg, pole_lon = -72.7 * kDeg;
  double lat = lat_deg * kDeg, lon = lon_deg * kDeg;
  double sin_gm = std::sin(lat) * std::sin(pole_lat) +
                  std::cos(lat) * std::cos(pole_lat) * std::cos(lon - pole_lon);
  return std::asin(std::clamp(sin_gm, -1.0, 1.0));
}
}  // namespace

double DipoleInclinationDeg(double lat_deg, double lon_deg) {
  return std::atan(2.0 * std::tan(GeomagneticLatitudeRad(lat_deg, lon_deg))) / kDeg;
}

DipoleField DipoleFieldAt(double lat_deg, double lon_deg) {
  constexpr double kB0Gauss = 0.298;  // |(g10, g11, h11)| of IGRF 2020, 29806 nT
  const double gm = GeomagneticLatitudeRad(lat_deg, lon_deg);
  DipoleField f;
  f.inclination_deg = DipoleInclinationDeg(lat_deg, lon_deg);
  f.horizontal_gauss = kB0Gauss * std::cos(gm);
  f.total_gauss = kB0Gauss * std::sqrt(1 + 3 * std::sin(gm) * std::sin(gm));
  return f;
}

}  // namespace navfuse
