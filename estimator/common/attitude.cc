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

namespace {

// What the IMU's pitch error is fitted on beside its constant (EstimateTiltCorrection's
// pitch_accel_time_s), low-passed as an AHRS's filter would: accel x less the gravity of the
// pitch without its fitted response, and the yaw rate squared (the centripetal acceleration
// accel x holds at the IMU's arm, which an AHRS may or may not follow).
constexpr int kAccelTerms = 2;
using AccelTerms = std::array<double, kAccelTerms>;

// One one-second window of EstimateTiltCorrection: what a tilt shift changes and what the
// attitude's Euler kinematics leave unexplained, about x (pitch) and y (roll), its samples and
// the acceleration terms' mean over them.
struct TiltWindow {
  double x_regressor = 0, x_residual = 0, y_regressor = 0, y_residual = 0;
  size_t begin = 0, end = 0;
  AccelTerms accel = {0.0, 0.0};
};

std::vector<TiltWindow> TiltWindows(const std::vector<ImuSample>& imu) {
  constexpr double kWindowS = 1.0;   // s
  constexpr double kMaxGapS = 0.2;   // a longer gap ends a window, s
  constexpr size_t kMinSamples = 8;  // per window
  constexpr size_t kEnd = 3;         // samples averaged at each end for the attitude change
  // Per window: the rates the gyro measured less those the attitude's Euler kinematics give
  // (roll rate - yaw rate sin(pitch), pitch rate cos(roll) + yaw rate sin(roll) cos(pitch)),
  // against what a tilt shift changes (-yaw rate cos(pitch), yaw rate cos(roll) cos(pitch)).
  std::vector<TiltWindow> rows;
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
                      w.z() * std::cos(roll) * std::cos(pitch), w.y() - ey, i, j});
    }
    i = j;
  }
  return rows;
}

// The acceleration terms low-passed over time_s (first order, causal), into each window's
// mean; response_rad (per sample, empty: none) is taken out of the pitch first.
void SetWindowAccel(const std::vector<ImuSample>& imu, double time_s,
                    const std::vector<double>& response_rad, std::vector<AccelTerms>* per_sample,
                    std::vector<TiltWindow>* rows) {
  per_sample->assign(imu.size(), AccelTerms{0.0, 0.0});
  AccelTerms state = {0.0, 0.0};
  double t_prev = kNaN;
  for (size_t i = 0; i < imu.size(); ++i) {
    double roll, pitch;
    SampleTilt(imu[i], &roll, &pitch);
    if (!response_rad.empty()) pitch -= response_rad[i];
    const double w_z = imu[i].gyro_rad_s.z();
    const AccelTerms x = {imu[i].accel_m_s2.x() - kGravity * std::sin(pitch), w_z * w_z};
    if (std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(imu[i].t_s)) {
      // The first usable sample starts the filter; a time going back holds it.
      const double dt = imu[i].t_s - t_prev;
      const double k = std::isfinite(t_prev) ? (dt > 0 ? 1.0 - std::exp(-dt / time_s) : 0.0) : 1.0;
      for (int m = 0; m < kAccelTerms; ++m) state[m] += k * (x[m] - state[m]);
      t_prev = imu[i].t_s;
    }
    (*per_sample)[i] = state;
  }
  for (TiltWindow& r : *rows) {
    r.accel = {0.0, 0.0};
    for (size_t k = r.begin; k < r.end; ++k)
      for (int m = 0; m < kAccelTerms; ++m) r.accel[m] += (*per_sample)[k][m] / (r.end - r.begin);
  }
}

// residual = gyro bias + regressor * (shift + sum of gain_m (accel_m - mean_m)), by least
// squares, mean_m the windows' mean; with_accel false: the shift alone (a constant error).
struct TiltFit {
  double shift = 0, sigma = kNaN;
  AccelTerms gain = {0.0, 0.0}, mean = {0.0, 0.0};
};
TiltFit FitTiltShift(const std::vector<TiltWindow>& rows, bool pitch_axis, bool with_accel) {
  const int np = with_accel ? 2 + kAccelTerms : 2;
  TiltFit f;
  for (const TiltWindow& r : rows)
    for (int m = 0; m < kAccelTerms; ++m) f.mean[m] += r.accel[m] / rows.size();
  auto design = [&](const TiltWindow& r, Eigen::VectorXd* x) {
    const double g = pitch_axis ? r.x_regressor : r.y_regressor;
    (*x)(0) = 1.0;
    (*x)(1) = g;
    for (int m = 0; m + 2 < np; ++m) (*x)(2 + m) = g * (r.accel[m] - f.mean[m]);
    return pitch_axis ? r.x_residual : r.y_residual;
  };
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(np, np);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(np), x(np);
  for (const TiltWindow& r : rows) {
    const double y = design(r, &x);
    ata += x * x.transpose();
    atb += x * y;
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(ata);
  const Eigen::VectorXd beta = ldlt.solve(atb);
  const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(np, np));
  if (ldlt.info() != Eigen::Success || !beta.allFinite() || !(cov(1, 1) > 0)) return TiltFit();
  double rss = 0;
  for (const TiltWindow& r : rows) {
    const double y = design(r, &x);
    rss += std::pow(y - x.dot(beta), 2);
  }
  f.shift = beta(1);
  f.sigma = std::sqrt(rss / (rows.size() - np) * cov(1, 1));
  for (int m = 0; m + 2 < np; ++m) f.gain[m] = beta(2 + m);
  return f;
}

// The pitch shift beside the pitch's response to the acceleration. That acceleration is
// accel x less the pitch's gravity, which carries the response itself (g x 2 deg per m/s^2 is a
// third of it): so the fitted response is taken out of the pitch and the fit repeated, twice
// (on the simulated drives b_a's error is then that of an IMU whose pitch does not respond).
TiltFit FitPitchShiftWithAccel(const std::vector<ImuSample>& imu, double time_s,
                               std::vector<TiltWindow>* rows) {
  constexpr int kRefits = 2;
  std::vector<double> response;
  std::vector<AccelTerms> accel;
  TiltFit f;
  for (int pass = 0; pass <= kRefits; ++pass) {
    if (pass > 0) {
      // The shift is minus the error, so the response is minus the gains' terms.
      response.assign(imu.size(), 0.0);
      for (size_t i = 0; i < imu.size(); ++i)
        for (int m = 0; m < kAccelTerms; ++m) response[i] -= f.gain[m] * (accel[i][m] - f.mean[m]);
    }
    SetWindowAccel(imu, time_s, response, &accel, rows);
    f = FitTiltShift(*rows, true, true);
    if (!std::isfinite(f.sigma)) return f;
  }
  return f;
}

}  // namespace

TiltCorrection EstimateTiltCorrection(const std::vector<ImuSample>& imu,
                                      double pitch_accel_time_s) {
  constexpr size_t kMinWindows = 60;  // for an estimate
  constexpr double kMaxSigma = 0.15 * kDeg;
  constexpr double kMaxShift = 3.0 * kDeg;
  TiltCorrection c;
  std::vector<TiltWindow> rows = TiltWindows(imu);
  if (rows.size() < kMinWindows) {
    c.note = "not levelled by the gyro: " + std::to_string(rows.size()) +
             " one-second windows with rates and attitude (" + std::to_string(kMinWindows) +
             " needed)";
    return c;
  }
  const TiltFit pitch = pitch_accel_time_s > 0
                            ? FitPitchShiftWithAccel(imu, pitch_accel_time_s, &rows)
                            : FitTiltShift(rows, true, false);
  const TiltFit roll = FitTiltShift(rows, false, false);
  c.pitch_rad = pitch.shift;
  c.sigma_pitch_rad = pitch.sigma;
  c.roll_rad = roll.shift;
  c.sigma_roll_rad = roll.sigma;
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
