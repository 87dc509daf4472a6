#include "estimator/smoother/prepared_drive.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivers/format.h"
#include "estimator/common/imu_rate.h"
#include "estimator/smoother/gyro_pitch.h"

namespace navfuse {
namespace smoother {
namespace {

// The usable IMU samples, on the time axis of the first, and the knots they span.
Status PrepareImu(const Drive& drive, const SmootherOptions& o, Prepared* p) {
  // --- IMU
  TiltCorrection& tilt = p->tilt;
  if (o.model.level_from_gyro) {
    tilt = EstimateTiltCorrection(drive.imu, o.model.tilt_pitch_accel_time_s);
    p->notes.push_back(tilt.note);
  }
  p->imu.reserve(drive.imu.size());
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
    if (o.model.use_imu_attitude) {
      // Euler yaw rate (ZYX): psi_dot = (q sin(roll) + r cos(roll)) / cos(pitch).
      if (std::isfinite(s.gyro_rad_s.y()))
        q.yaw_rate = (s.gyro_rad_s.y() * std::sin(q.roll) + s.gyro_rad_s.z() * std::cos(q.roll)) /
                     std::cos(q.pitch);
      q.g_sin_pitch = kGravity * std::sin(pitch);
      q.imu_pitch = pitch;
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
  if (p->imu.size() < static_cast<size_t>(o.prepare.min_imu_samples))
    return Status::Error(
        Printf("smoother: fewer than %d usable IMU samples", o.prepare.min_imu_samples));
  const PitchSource pitch = SmootherPitchSource(drive, o);
  if (pitch == PitchSource::kGyroHeld) {
    std::string note;
    GyroAidedPitch(o.model, 2.0 * o.knots.max_sample_hold_s, &p->imu, &note);
    if (!note.empty()) p->notes.push_back(note);
  } else if (pitch == PitchSource::kImu && o.model.gyro_pitch_tau_s > 0)
    p->notes.push_back(Printf(
        "pitch: the IMU's own (its samples at %.3g Hz are too sparse to integrate the gyro's "
        "pitch from; at least %.0f Hz)",
        MeasureImuRate(drive.imu).hz, o.model.gyro_pitch_min_rate_hz));
  p->t0_unix = p->imu.front().t;
  for (ImuPoint& q : p->imu) q.t -= p->t0_unix;
  const double t_end = p->imu.back().t;
  p->dt = o.knots.knot_interval_s;
  p->num_knots = static_cast<int>(std::floor(t_end / p->dt)) + 1;
  if (p->num_knots < 3) return Status::Error("smoother: drive shorter than three knots");
  return Status::Ok();
}

// The usable fixes inside the IMU's span, in the local frame of the first.
Status PrepareFixes(const Drive& drive, const SmootherOptions& o, Prepared* p) {
  const double t_end = p->imu.back().t;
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
  p->gps_altitude_suspect = GpsAltitudeSuspects(drive.gps, o.gps_altitude);
  const std::vector<bool>& suspect = p->gps_altitude_suspect;
  const std::string note = GpsAltitudeNote(drive.gps, suspect, o.gps_altitude, p->t0_unix);
  if (!note.empty()) p->notes.push_back(note);
  for (size_t i = 0; i < drive.gps.size(); ++i) {
    const GpsFix& f = drive.gps[i];
    if (!std::isfinite(f.lat_deg) || !std::isfinite(f.lon_deg) || !std::isfinite(f.t_s)) continue;
    FixPoint x;
    x.unix_s = f.t_s;
    x.t = f.t_s - p->t0_unix;
    if (x.t < 0 || x.t > t_end) continue;
    if (!p->fixes.empty() && x.t <= p->fixes.back().t) continue;
    x.en = p->frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
    const double hdop = std::isfinite(f.hdop) && f.hdop > 0 ? f.hdop : o.noise.gps_default_hdop;
    x.sigma_m = o.noise.gps_white_sigma_m * hdop;
    x.hdop = hdop;
    if (suspect[i] && x.sigma_m < o.gps_altitude.suspect_sigma_m) {
      // The receiver velocity's sigma scales with the HDOP as the position's does.
      x.hdop *= o.gps_altitude.suspect_sigma_m / x.sigma_m;
      x.sigma_m = o.gps_altitude.suspect_sigma_m;
    }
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
      if (span <= 0 || span > o.prepare.gps_difference_max_span_s) continue;
      const Eigen::Vector2d d = b.en - a.en;
      if (!std::isfinite(x.speed)) x.speed = d.norm() / span;
      if (!std::isfinite(x.course) &&
          d.norm() / span > o.prepare.gps_difference_course_min_speed_m_s)
        x.course = std::atan2(d.x(), d.y());
    }
  }

  return Status::Ok();
}

// The magnetometer's mean (and the roll/pitch levelling it) over each knot's interval.
void KnotMagnetometer(Prepared* p) {
  const int K = p->num_knots;
  const double dt = p->dt;
  // --- per knot: magnetometer mean and stationary test
  p->mag.assign(K, MagnetometerSample{});
  p->mag_ok.assign(K, 0);
  p->mag_measured.assign(K, 0);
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
}

// The bias knots each interval uses, and the drive's mean roll and pitch.
void BiasKnotsAndMeanTilt(const SmootherOptions& o, Prepared* p) {
  const int K = p->num_knots;
  const double dt = p->dt;
  // --- bias knots
  p->bias_dt = o.knots.bias_knot_interval_s;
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
}

}  // namespace

}  // namespace smoother

PitchSource SmootherPitchSource(const Drive& drive, const SmootherOptions& o) {
  // Without the IMU's own pitch there is no level to hold the gyro's to.
  const bool attitude = std::any_of(drive.imu.begin(), drive.imu.end(),
                                    [](const ImuSample& s) { return s.has_attitude(); });
  if (!o.model.use_imu_attitude || !attitude) return PitchSource::kNone;
  if (o.model.gyro_pitch_tau_s <= 0 ||
      MeasureImuRate(drive.imu).hz < o.model.gyro_pitch_min_rate_hz)
    return PitchSource::kImu;
  return PitchSource::kGyroHeld;
}

namespace smoother {

Status PrepareDrive(const Drive& drive, const SmootherOptions& o, Prepared* p) {
  Status st = PrepareImu(drive, o, p);
  if (st.ok()) st = PrepareFixes(drive, o, p);
  if (!st.ok()) return st;
  KnotMagnetometer(p);
  BiasKnotsAndMeanTilt(o, p);
  return Status::Ok();
}

}  // namespace smoother
}  // namespace navfuse
