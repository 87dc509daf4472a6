#include "estimator/simulation/simulator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <utility>
#include <vector>

#include "drivers/drive_log.h"
#include "drivers/sentences.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "estimator/simulation/random.h"
#include "estimator/simulation/route.h"

namespace navfuse {
namespace {
using simulation::FitRoute;
using simulation::GaussMarkov;
using simulation::GradeAt;
using simulation::GradeState;
using simulation::PathState;
using simulation::Rng;
using simulation::Route;
using simulation::SpatialProcess;
using simulation::SpeedState;
using simulation::StreetProcess;
using simulation::WrapPi;

// One stream per noise source, so switching one off leaves the others as they were.
enum StreamId : uint64_t {
  kGyroStream = 1,
  kAccelStream,
  kMagStream,
  kAhrsStream,
  kImuTimeStream,
  kImuDropStream,
  kGpsErrorStream,
  kGpsDefectStream,
  kGpsTimeStream,
  kHdopStream,
  kDisturbanceStream,
  kBiasStream,
  kCamberStream,
  kMagEnvironmentStream,
  kMagStreetStream,
};

// ---------------------------------------------------------------- rotations
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

int64_t ToNs(double t_s) {
  // Split to keep nanoseconds exact for Unix times near 1.7e9 s.
  const double whole = std::floor(t_s);
  return static_cast<int64_t>(whole) * 1000000000LL +
         static_cast<int64_t>(std::llround((t_s - whole) * 1e9));
}

std::string NoFixGga(double tod_s) {
  char b[96];
  const long long ms = std::llround(tod_s * 1000.0) % 86400000LL;
  std::snprintf(b, sizeof b, "GPGGA,%02lld%02lld%06.3f,,,,,0,00,,,M,,M,,", ms / 3600000,
                (ms / 60000) % 60, (ms % 60000) / 1000.0);
  return WithChecksum(b);
}

std::string VoidRmc(double utc_s) {
  const double tod = std::fmod(utc_s, 86400.0);
  const long long ms = std::llround(tod * 1000.0) % 86400000LL;
  std::time_t tt = static_cast<std::time_t>(std::floor(utc_s));
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char b[96];
  std::snprintf(b, sizeof b, "GPRMC,%02lld%02lld%06.3f,V,,,,,,,%02d%02d%02d,,,N", ms / 3600000,
                (ms / 60000) % 60, (ms % 60000) / 1000.0, tm.tm_mday, tm.tm_mon + 1,
                tm.tm_year % 100);
  return WithChecksum(b);
}

}  // namespace

const char* FixKindName(FixKind k) {
  switch (k) {
    case FixKind::kGood:
      return "good";
    case FixKind::kOutlier:
      return "outlier";
    case FixKind::kHeld:
      return "held";
    case FixKind::kFrozen:
      return "frozen";
    case FixKind::kNoFix:
      return "no_fix";
  }
  return "?";
}

SimulatorOptions NoiseFreeOptions(SimulatorOptions o) {
  o.gyro_noise_deg_s_rthz = 0;
  o.gyro_bias_walk_rad_s_rts = 0;
  o.gyro_vibration_rad_s = 0;
  o.gyro_vibration_per_speed = 0;
  o.gyro_z_vibration_per_speed = 0;
  o.accel_noise_mg_rthz = 0;
  o.accel_bias_walk_m_s2_rts = 0;
  o.vibration_idle_m_s2 = 0;
  o.vibration_per_speed_m_s2 = 0;
  o.mag_noise_gauss = 0;
  o.mag_disturbances = 0;
  o.mag_environment_gauss = 0;
  o.mag_street_gauss = 0;
  o.ahrs_yaw_drift_deg_rts = 0;
  o.ahrs_noise_deg = 0;
  o.imu_jitter_s = 0;
  o.imu_drop_probability = 0;
  o.gps_latency_jitter_s = 0;
  o.gps_white_sigma_m = 0;
  o.gps_wander_sigma_m = 0;
  o.hdop_sigma = 0;
  o.gps_outlier_probability = 0;
  o.gps_dropout_start_fraction = -1;
  o.gps_frozen_probability = 0;
  o.gps_static_hold = false;
  o.gps_speed_sigma_m_s = 0;
  return o;
}

Eigen::Vector2d AhrsTiltBiasRad(const SimulatorOptions& o) {
  Eigen::Vector2d b(o.ahrs_pitch_bias_deg * kDeg, o.ahrs_roll_bias_deg * kDeg);
  if (o.ahrs_tilt_from_accel)
    b += Eigen::Vector2d(o.accel_bias_x_m_s2 / o.velocity_scale, -o.accel_bias_y_m_s2) / kGravity;
  return b;
}

SimulatorOptions PlanarOptions(SimulatorOptions o) {
  o.hill_grade_deg = 0;
  o.road_camber_deg = 0;
  o.mount_roll_deg = 0;
  o.mount_pitch_deg = 0;
  o.mount_yaw_deg = 0;
  o.pitch_per_accel_deg = 0;
  o.roll_per_lateral_accel_deg = 0;
  return o;
}

std::string CheckSimulatorOptions(const SimulatorOptions& o) {
  if (!(o.duration_s > 0 && o.duration_s <= 86400)) return "duration must be in (0, 86400] s";
  if (!(o.imu_rate_hz > 0 && o.imu_rate_hz <= 1000)) return "IMU rate must be in (0, 1000] Hz";
  if (!(o.gps_rate_hz > 0 && o.gps_rate_hz <= 20)) return "GPS rate must be in (0, 20] Hz";
  if (o.circles < 0 || o.circles > 50) return "circles must be 0..50";
  if (!(o.circle_radius_m >= 3)) return "circle radius must be at least 3 m";
  if (!(o.circle_speed_m_s > 0)) return "circle speed must be positive";
  if (!(o.max_speed_m_s > 1)) return "max speed must exceed 1 m/s";
  if (!(o.accel_max_m_s2 > 0 && o.brake_max_m_s2 > 0 && o.lateral_accel_max_m_s2 > 0))
    return "acceleration limits must be positive";
  if (!(o.turn_radius_m >= 3)) return "turn radius must be at least 3 m";
  if (!(std::fabs(o.soft_iron.determinant()) > 1e-6)) return "soft iron matrix is singular";
  if (!(o.field_gauss > 0)) return "field strength must be positive";
  if (o.gps_wander_tau_s <= 0) return "GPS wander time constant must be positive";
  if (o.gps_outlier_max_m < o.gps_outlier_min_m) return "GPS outlier max below min";
  if (o.start_rest_s < 0 || o.end_rest_s < 0 || o.pause_after_circles_s < 0)
    return "rest times must not be negative";
  return {};
}

Eigen::Vector2d TruthEnu(const TruthEpoch& e, const LocalFrame& frame) {
  return frame.ToEnu(e.lat_deg, e.lon_deg, 0.0).head<2>();
}

namespace {

// What does not change along the drive: the mount, the Earth field, the soft iron, the
// roadside processes met along the road and the white-noise levels per sample.
struct ImuModel {
  Eigen::Matrix3d r_mount, s_inv;
  Eigen::Vector3d m_ned, gyro_bias_xy;
  SpatialProcess camber;
  std::vector<SpatialProcess> environment;  // one per NED axis, gauss
  std::vector<StreetProcess> street;        // one per NED axis, gauss
  // Magnetic disturbances: fixed fields in the navigation frame met along the loop.
  struct Disturbance {
    double t_mid, half;
    Eigen::Vector3d field;
  };
  std::vector<Disturbance> disturbances;
  double gyro_white = 0, accel_white = 0;
  double kp = 0, kr = 0;  // pitch per V_dot and roll per lateral acceleration, rad per m/s^2
};

ImuModel MakeImuModel(const SimulatorOptions& o, const Route& route) {
  Rng dist_rng(o.seed, kDisturbanceStream), camber_rng(o.seed, kCamberStream);
  Rng env_rng(o.seed, kMagEnvironmentStream), street_rng(o.seed, kMagStreetStream);
  const double s_max = route.path.length() + 100.0;
  const double dec = o.declination_deg * kDeg, inc = o.inclination_deg * kDeg;
  ImuModel m;
  m.r_mount =
      Rz(-o.mount_yaw_deg * kDeg) * Ry(o.mount_pitch_deg * kDeg) * Rx(o.mount_roll_deg * kDeg);
  m.s_inv = o.soft_iron.inverse();
  m.m_ned = o.field_gauss * Eigen::Vector3d(std::cos(inc) * std::cos(dec),
                                            std::cos(inc) * std::sin(dec), std::sin(inc));
  m.gyro_bias_xy = Eigen::Vector3d(o.gyro_bias_x_rad_s, o.gyro_bias_y_rad_s, 0.0);
  m.camber = SpatialProcess(o.road_camber_deg * kDeg, o.road_camber_length_m, s_max, &camber_rng);
  for (int i = 0; i < 3; ++i)
    m.environment.emplace_back(o.mag_environment_gauss, o.mag_environment_length_m, s_max,
                               &env_rng);
  const std::vector<std::pair<double, double>> turns = route.path.Turns();
  for (int i = 0; i < 3; ++i) m.street.emplace_back(o.mag_street_gauss, turns, &street_rng);
  const double loop_len_s =
      std::max(0.0, std::min(o.duration_s, route.speed.end_time()) - route.loop_t0);
  for (int i = 0; i < o.mag_disturbances; ++i) {
    Eigen::Vector3d d(dist_rng.Normal(), dist_rng.Normal(), dist_rng.Normal());
    d *= o.mag_disturbance_gauss / std::max(1e-9, d.norm());
    m.disturbances.push_back({route.loop_t0 + (i + 1.0) / (o.mag_disturbances + 1.0) * loop_len_s,
                              0.5 * o.mag_disturbance_s, d});
  }
  m.gyro_white = o.gyro_noise_deg_s_rthz * kDeg * std::sqrt(o.imu_rate_hz);
  m.accel_white = o.accel_noise_mg_rthz * 1e-3 * kGravity * std::sqrt(o.imu_rate_hz);
  m.kp = o.pitch_per_accel_deg * kDeg;
  m.kr = o.roll_per_lateral_accel_deg * kDeg;
  return m;
}

// Where the car is along the drive: the road position it reached and its distance.
struct RoadPosition {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  // ENU, m
  double s_prev = 0.0;                            // distance at the previous epoch, m
};

// The truth of IMU epoch k at t_rel: position, kinematics, attitude, the IMU's rates, specific
// force and magnetic field.
void TruthEpochAt(const SimulatorOptions& o, const Route& route, const ImuModel& m,
                  const LocalFrame& frame, int k, double t_rel, RoadPosition* road,
                  TruthEpoch* truth) {
  const SpeedState sp = route.speed.At(t_rel);
  const PathState ps = route.path.At(sp.s);
  const GradeState gs = GradeAt(route.hills, sp.s);
  TruthEpoch& tr = *truth;
  tr.t_s = o.start_unix_s + t_rel;
  auto psi_grade = [&](double s, double* psi, double* grade) {
    *psi = route.path.At(s).psi;
    *grade = GradeAt(route.hills, s).grade;
  };
  Eigen::Vector3d& pos = road->pos;
  double& s_prev = road->s_prev;

  // Position: Simpson over the step of the road-direction vector.
  if (k > 0 && sp.s > s_prev) {
    double p0, g0, p1, g1, p2, g2;
    psi_grade(s_prev, &p0, &g0);
    psi_grade(0.5 * (s_prev + sp.s), &p1, &g1);
    psi_grade(sp.s, &p2, &g2);
    auto dir = [](double psi, double g) {
      return Eigen::Vector3d(std::sin(psi) * std::cos(g), std::cos(psi) * std::cos(g), std::sin(g));
    };
    pos += (sp.s - s_prev) / 6.0 * (dir(p0, g0) + 4.0 * dir(p1, g1) + dir(p2, g2));
  }
  s_prev = sp.s;
  tr.east_m = pos.x();
  tr.north_m = pos.y();
  tr.up_m = pos.z();
  const Eigen::Vector3d geo = frame.ToGeodetic(pos);
  tr.lat_deg = geo.x();
  tr.lon_deg = geo.y();
  tr.alt_m = geo.z();
  tr.distance_m = sp.s;

  // Kinematics of the car.
  const double v = sp.v, vdot = sp.vdot;
  const double psi_dot = ps.kappa * v;
  const double psi_ddot = ps.dkappa_ds * v * v + ps.kappa * vdot;
  const double theta = gs.grade + m.kp * vdot;
  double camber_slope = 0.0;
  const double phi = m.camber.At(sp.s, &camber_slope) - m.kr * psi_dot * v;
  const double theta_dot = gs.dgrade_ds * v + m.kp * sp.vddot;
  const double phi_dot = camber_slope * v - m.kr * (psi_ddot * v + psi_dot * vdot);
  const double sth = std::sin(theta), cth = std::cos(theta);
  const double sph = std::sin(phi), cph = std::cos(phi);
  const double p = phi_dot - psi_dot * sth;
  const double q = theta_dot * cph + psi_dot * sph * cth;
  const double r = -theta_dot * sph + psi_dot * cph * cth;
  // The x and y angular accelerations are left out of the lever-arm term: with x_c ~1 m
  // they are below 0.01 m/s^2, and the pitch model's jerk steps would make them spikes.
  const double r_dot = psi_ddot * cph * cth;
  const double xc = o.x_c_m;
  const Eigen::Vector3d f_car(vdot - (q * q + r * r) * xc + kGravity * sth,
                              r * v + r_dot * xc + p * q * xc - kGravity * sph * cth,
                              -q * v + p * r * xc - kGravity * cph * cth);
  const Eigen::Vector3d w_car(p, q, r);
  const Eigen::Matrix3d r_nav_imu = Rz(ps.psi) * Ry(theta) * Rx(phi) * m.r_mount;

  tr.heading_rad = ps.psi;
  tr.speed_m_s = v;
  tr.accel_m_s2 = vdot;
  tr.yaw_rate_rad_s = psi_dot;
  tr.yaw_accel_rad_s2 = psi_ddot;
  tr.grade_rad = gs.grade;
  tr.pitch_rad = std::asin(std::clamp(-r_nav_imu(2, 0), -1.0, 1.0));
  tr.roll_rad = std::atan2(r_nav_imu(2, 1), r_nav_imu(2, 2));
  tr.rate_rad_s = m.r_mount.transpose() * w_car;
  tr.force_m_s2 = m.r_mount.transpose() * f_car;
  Eigen::Vector3d field_nav = m.m_ned;
  for (int i = 0; i < 3; ++i) field_nav[i] += m.environment[i].At(sp.s) + m.street[i].At(sp.s);
  for (const ImuModel::Disturbance& d : m.disturbances) {
    const double u = (tr.t_s - o.start_unix_s - d.t_mid) / d.half;
    if (std::fabs(u) < 1.0) field_nav += d.field * 0.5 * (1.0 + std::cos(kPi * u));
  }
  tr.mag_gauss = r_nav_imu.transpose() * field_nav;
}

// The slow errors: the gyro and accel biases' random walks, the AHRS's yaw drift and its
// low-passed V_dot; with the sums for the biases' means.
struct SlowErrors {
  double bg = 0, ba = 0, ahrs_drift = 0.0;
  double ahrs_accel = 0.0;  // V_dot low-passed over ahrs_pitch_accel_time_s (the AHRS's pitch)
  double bg_sum = 0, ba_sum = 0;
  // The previous sample's draws of the x/y road vibration (MeasureImu).
  double vibration_x = 0, vibration_y = 0;
};

// The random streams of the IMU's sample errors.
struct ImuRngs {
  explicit ImuRngs(uint64_t seed)
      : gyro(seed, kGyroStream),
        accel(seed, kAccelStream),
        mag(seed, kMagStream),
        ahrs(seed, kAhrsStream),
        time(seed, kImuTimeStream),
        drop(seed, kImuDropStream),
        bias(seed, kBiasStream) {}
  Rng gyro, accel, mag, ahrs, time, drop, bias;
};

void StepSlowErrors(const SimulatorOptions& o, int k, double dt, double vdot, ImuRngs* rng,
                    SlowErrors* e, TruthEpoch* tr) {
  Rng& bias_rng = rng->bias;
  Rng& ahrs_rng = rng->ahrs;
  double& bg = e->bg;
  double& ba = e->ba;
  double& ahrs_drift = e->ahrs_drift;
  double& ahrs_accel = e->ahrs_accel;
  ahrs_accel =
      o.ahrs_pitch_accel_time_s > 0
          ? ahrs_accel + (1.0 - std::exp(-dt / o.ahrs_pitch_accel_time_s)) * (vdot - ahrs_accel)
          : vdot;
  if (k > 0) {
    bg += o.gyro_bias_walk_rad_s_rts * std::sqrt(dt) * bias_rng.Normal();
    ba += o.accel_bias_walk_m_s2_rts * std::sqrt(dt) * bias_rng.Normal();
    ahrs_drift += o.ahrs_yaw_drift_deg_rts * kDeg * std::sqrt(dt) * ahrs_rng.Normal();
  }
  tr->gyro_bias_z_rad_s = bg;
  tr->accel_bias_x_m_s2 = ba;
  e->bg_sum += bg;
  e->ba_sum += ba;
}

// The sample as the VN-100 sends it (without its time stamp).
ImuSample MeasureImu(const SimulatorOptions& o, const ImuModel& m, const TruthEpoch& tr,
                     SlowErrors* slow, ImuRngs* rng) {
  const SlowErrors& e = *slow;
  const double v = tr.speed_m_s;
  const double psi = tr.heading_rad;
  const double gyro_white = m.gyro_white, accel_white = m.accel_white, sa = o.velocity_scale;
  const double bg = e.bg, ba = e.ba, ahrs_drift = e.ahrs_drift, ahrs_accel = e.ahrs_accel;
  Rng& gyro_rng = rng->gyro;
  Rng& accel_rng = rng->accel;
  Rng& mag_rng = rng->mag;
  Rng& ahrs_rng = rng->ahrs;
  ImuSample s;
  // Road vibration about x and y is the body rocking on its suspension: a rate whose angle stays
  // bounded, so each sample's is the difference of two draws (over sqrt 2, the same sigma). A
  // white rate would integrate to a pitch wandering by 0.6 deg over 30 s at 10 m/s.
  const double vxy = o.gyro_vibration_rad_s + o.gyro_vibration_per_speed * v;
  const double gz_sigma =
      std::hypot(gyro_white, o.gyro_vibration_rad_s + o.gyro_z_vibration_per_speed * v);
  const double vib = o.vibration_idle_m_s2 + o.vibration_per_speed_m_s2 * v;
  const double ax_sigma = std::hypot(accel_white, vib);
  const double az_sigma = std::hypot(accel_white, 1.2 * vib);
  s.gyro_rad_s = tr.rate_rad_s + m.gyro_bias_xy + Eigen::Vector3d(0, 0, bg);
  const double nx = gyro_rng.Normal(), ny = gyro_rng.Normal();
  s.gyro_rad_s.x() += gyro_white * gyro_rng.Normal() + vxy * (nx - e.vibration_x) / std::sqrt(2.0);
  s.gyro_rad_s.y() += gyro_white * gyro_rng.Normal() + vxy * (ny - e.vibration_y) / std::sqrt(2.0);
  slow->vibration_x = nx;
  slow->vibration_y = ny;
  s.gyro_rad_s.z() += gz_sigma * gyro_rng.Normal();
  s.accel_m_s2 = tr.force_m_s2 + Eigen::Vector3d(0, o.accel_bias_y_m_s2, o.accel_bias_z_m_s2);
  s.accel_m_s2.x() = (tr.force_m_s2.x() + ba) / sa;
  s.accel_m_s2.x() += ax_sigma * accel_rng.Normal();
  s.accel_m_s2.y() += ax_sigma * accel_rng.Normal();
  s.accel_m_s2.z() += az_sigma * accel_rng.Normal();
  s.mag_gauss = m.s_inv * tr.mag_gauss + o.hard_iron_gauss;
  for (int i = 0; i < 3; ++i) s.mag_gauss[i] += o.mag_noise_gauss * mag_rng.Normal();
  const double ahrs_noise = o.ahrs_noise_deg * kDeg;
  s.yaw_rad = WrapPi(psi + o.ahrs_yaw_offset_deg * kDeg +
                     o.ahrs_yaw_error_amplitude_deg * kDeg * std::sin(psi + 40.0 * kDeg) +
                     ahrs_drift + ahrs_noise * ahrs_rng.Normal());
  // Levelled by its own accelerometer: the x bias as the scaled reading shows it.
  const double tilt_bx = o.ahrs_tilt_from_accel ? ba / sa / kGravity : 0.0;
  const double tilt_by = o.ahrs_tilt_from_accel ? -o.accel_bias_y_m_s2 / kGravity : 0.0;
  s.pitch_rad = tr.pitch_rad + tilt_bx + o.ahrs_pitch_bias_deg * kDeg +
                o.ahrs_pitch_per_accel_deg * kDeg * ahrs_accel + ahrs_noise * ahrs_rng.Normal();
  s.roll_rad = tr.roll_rad + tilt_by + o.ahrs_roll_bias_deg * kDeg + ahrs_noise * ahrs_rng.Normal();
  return s;
}

// Step 1. The truth at every IMU epoch and the IMU's samples with their log lines; returns the
// slow errors' sums.
SlowErrors SimulateImu(const SimulatorOptions& o, const Route& route, const LocalFrame& frame,
                       int n, SimulatedDrive* sim) {
  SimulationSummary& sum = sim->summary;
  const double dt = 1.0 / o.imu_rate_hz;
  const ImuModel model = MakeImuModel(o, route);
  ImuRngs rng(o.seed);
  SlowErrors slow;
  slow.bg = o.gyro_bias_z_rad_s;
  slow.ba = o.accel_bias_x_m_s2;
  sim->truth.resize(n);
  std::vector<LogLine>& lines = sim->drive.lines;
  lines.reserve(n + static_cast<size_t>(3 * o.duration_s * o.gps_rate_hz) + 16);
  RoadPosition road;
  const int64_t t0_ns = ToNs(o.start_unix_s);
  for (int k = 0; k < n; ++k) {
    const double t_rel = k * dt;
    TruthEpoch& tr = sim->truth[k];
    TruthEpochAt(o, route, model, frame, k, t_rel, &road, &tr);
    StepSlowErrors(o, k, dt, tr.accel_m_s2, &rng, &slow, &tr);
    ImuSample s = MeasureImu(o, model, tr, &slow, &rng);
    const double jitter = rng.time.Clipped(o.imu_jitter_s);
    const bool dropped = rng.drop.Uniform() < o.imu_drop_probability;
    tr.sent = !dropped;
    if (dropped) {
      ++sum.imu_dropped;
      continue;
    }
    const int64_t t_ns = t0_ns + std::llround(k * 1e9 / o.imu_rate_hz) + std::llround(jitter * 1e9);
    s.t_s = t_ns * 1e-9;
    sim->drive.imu.push_back(s);
    lines.push_back({t_ns, Stream::kImu, EncodeVnymr(s)});
  }
  sum.imu_samples = static_cast<int>(sim->drive.imu.size());
  return slow;
}

// The receiver: its error processes and random streams, and what it sent last.
struct GpsReceiver {
  explicit GpsReceiver(const SimulatorOptions& o)
      : gps_rng(o.seed, kGpsErrorStream),
        defect_rng(o.seed, kGpsDefectStream),
        gtime_rng(o.seed, kGpsTimeStream),
        hdop_rng(o.seed, kHdopStream),
        wander_e(o.gps_wander_sigma_m, o.gps_wander_tau_s, &gps_rng),
        wander_n(o.gps_wander_sigma_m, o.gps_wander_tau_s, &gps_rng),
        wander_u(o.gps_wander_sigma_m * o.gps_vertical_factor, o.gps_wander_tau_s, &gps_rng),
        hdop_gm(o.hdop_sigma, 120.0, &hdop_rng) {}
  GpsReceiver(const GpsReceiver&) = delete;  // the processes point at the streams
  GpsReceiver& operator=(const GpsReceiver&) = delete;

  Rng gps_rng, defect_rng, gtime_rng, hdop_rng;
  GaussMarkov wander_e, wander_n, wander_u, hdop_gm;
  std::string last_gga, last_rmc;
  GpsFix last_sent;
  bool have_last = false;
  double last_course = 0.0;
};

// One fix's truth and errors before the receiver decides what it sends.
struct FixDraw {
  double v = 0, true_up = 0, hdop = 0;
  double err_e = 0, err_n = 0, err_u = 0;  // position error, m
  double ve = 0, vn = 0;                   // measured velocity, m/s
  bool outlier = false, frozen = false;
  double out_mag = 0, out_dir = 0;  // the outlier's size (m) and direction (rad)
  double latency = 0;               // s
};

// The truth at the fix time t_fix (the antenna, between the two IMU epochs around it) into tf,
// and the fix's errors, drawn in the streams' fixed order.
FixDraw DrawFix(const SimulatorOptions& o, const std::vector<TruthEpoch>& truth, double dt,
                double t_fix, GpsReceiver* rx, TruthFix* truth_fix) {
  const int n = static_cast<int>(truth.size());
  TruthFix& tf = *truth_fix;
  Rng& gps_rng = rx->gps_rng;
  Rng& defect_rng = rx->defect_rng;
  const double u = (t_fix - o.start_unix_s) / dt;
  const int k0 = std::min(n - 1, static_cast<int>(std::floor(u)));
  const int k1 = std::min(n - 1, k0 + 1);
  const double a = std::clamp(u - k0, 0.0, 1.0);
  const TruthEpoch& e0 = truth[k0];
  const TruthEpoch& e1 = truth[k1];
  auto lerp = [a](double x0, double x1) { return x0 + a * (x1 - x0); };
  const double psi = lerp(e0.heading_rad, e1.heading_rad);
  const double v = lerp(e0.speed_m_s, e1.speed_m_s);
  const double psi_dot = lerp(e0.yaw_rate_rad_s, e1.yaw_rate_rad_s);
  const double cg = std::cos(lerp(e0.grade_rad, e1.grade_rad));
  const double xa = o.gps_antenna_x_m;
  tf.fix_utc_s = t_fix;
  tf.true_east_m = lerp(e0.east_m, e1.east_m) + xa * std::sin(psi);
  tf.true_north_m = lerp(e0.north_m, e1.north_m) + xa * std::cos(psi);
  const double true_up = lerp(e0.up_m, e1.up_m);
  const double hdop =
      std::round(std::clamp(o.hdop_mean + rx->hdop_gm.value(), 0.6, 5.0) * 10.0) / 10.0;
  tf.hdop = hdop;
  tf.wander_east_m = rx->wander_e.value();
  tf.wander_north_m = rx->wander_n.value();
  double err_e = tf.wander_east_m + o.gps_white_sigma_m * hdop * gps_rng.Normal();
  double err_n = tf.wander_north_m + o.gps_white_sigma_m * hdop * gps_rng.Normal();
  const double err_u =
      rx->wander_u.value() + o.gps_white_sigma_m * o.gps_vertical_factor * hdop * gps_rng.Normal();
  const double ve = v * cg * std::sin(psi) + psi_dot * xa * std::cos(psi) +
                    o.gps_speed_sigma_m_s * gps_rng.Normal();
  const double vn = v * cg * std::cos(psi) - psi_dot * xa * std::sin(psi) +
                    o.gps_speed_sigma_m_s * gps_rng.Normal();
  const bool outlier = defect_rng.Uniform() < o.gps_outlier_probability;
  const double out_mag =
      o.gps_outlier_min_m + (o.gps_outlier_max_m - o.gps_outlier_min_m) * defect_rng.Uniform();
  const double out_dir = 2.0 * kPi * defect_rng.Uniform();
  const bool frozen = defect_rng.Uniform() < o.gps_frozen_probability;
  const double latency = o.gps_latency_s + rx->gtime_rng.Clipped(o.gps_latency_jitter_s);
  tf.receive_s = t_fix + latency;
  FixDraw d;
  d.v = v;
  d.true_up = true_up;
  d.hdop = hdop;
  d.err_e = err_e;
  d.err_n = err_n;
  d.err_u = err_u;
  d.ve = ve;
  d.vn = vn;
  d.outlier = outlier;
  d.frozen = frozen;
  d.out_mag = out_mag;
  d.out_dir = out_dir;
  d.latency = latency;
  return d;
}

// What the receiver sends for fix j: no-fix sentences in the dropout, the last sentences again
// when frozen, else the fix with its errors (held while standing, with gps_static_hold).
void SendFix(const SimulatorOptions& o, const LocalFrame& frame, int j, double gdt, double drop_t0,
             double drop_t1, FixDraw d, TruthFix tf, GpsReceiver* rx, SimulatedDrive* sim) {
  SimulationSummary& sum = sim->summary;
  std::vector<LogLine>& lines = sim->drive.lines;
  std::string& last_gga = rx->last_gga;
  std::string& last_rmc = rx->last_rmc;
  GpsFix& last_sent = rx->last_sent;
  bool& have_last = rx->have_last;
  double& last_course = rx->last_course;
  const double t_fix = tf.fix_utc_s;
  const double v = d.v, hdop = d.hdop, latency = d.latency;
  double err_e = d.err_e, err_n = d.err_n;
  const double err_u = d.err_u, ve = d.ve, vn = d.vn, out_mag = d.out_mag, out_dir = d.out_dir;
  const double true_up = d.true_up;
  const bool outlier = d.outlier, frozen = d.frozen;
  const int64_t gga_ns = ToNs(o.start_unix_s) + std::llround((j * gdt + latency) * 1e9);
  const int64_t rmc_ns = gga_ns + 80000000LL;  // the GGA's ~75 bytes at 9600 baud

  if (std::isfinite(drop_t0) && t_fix >= drop_t0 && t_fix < drop_t1) {
    tf.kind = FixKind::kNoFix;
    ++sum.gps_no_fix;
    lines.push_back({gga_ns, Stream::kGps, NoFixGga(std::fmod(t_fix, 86400.0))});
    if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, VoidRmc(t_fix)});
    have_last = false;
    sim->fixes.push_back(tf);
    return;
  }
  if (frozen && have_last) {
    tf.kind = FixKind::kFrozen;
    ++sum.gps_frozen;
    const Eigen::Vector3d enu = frame.ToEnu(last_sent.lat_deg, last_sent.lon_deg);
    tf.error_east_m = enu.x() - tf.true_east_m;
    tf.error_north_m = enu.y() - tf.true_north_m;
    lines.push_back({gga_ns, Stream::kGps, last_gga});
    if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, last_rmc});
    sim->fixes.push_back(tf);
    return;
  }
  GpsFix fix;
  fix.t_s = gga_ns * 1e-9;
  fix.utc_s = t_fix;
  fix.time_of_day_s = std::fmod(t_fix, 86400.0);
  fix.fix_quality = o.gps_fix_quality;
  fix.hdop = hdop;
  fix.satellites = static_cast<int>(std::clamp(std::round(13.0 - 3.0 * hdop), 4.0, 12.0));
  double speed = std::hypot(ve, vn);
  double course = std::atan2(ve, vn) / kDeg;
  if (course < 0) course += 360.0;
  Eigen::Vector3d reported;
  if (o.gps_static_hold && have_last && v < 0.3) {
    tf.kind = FixKind::kHeld;
    ++sum.gps_held;
    reported = frame.ToEnu(last_sent.lat_deg, last_sent.lon_deg, last_sent.alt_m);
    speed = 0.0;
    course = last_course;
  } else {
    if (outlier) {
      tf.kind = FixKind::kOutlier;
      ++sum.gps_outliers;
      err_e += out_mag * std::sin(out_dir);
      err_n += out_mag * std::cos(out_dir);
    }
    reported = Eigen::Vector3d(tf.true_east_m + err_e, tf.true_north_m + err_n, true_up + err_u);
    if (speed < 0.5) course = last_course;  // course over ground is noise when standing
  }
  const Eigen::Vector3d geo = frame.ToGeodetic(reported);
  fix.lat_deg = geo.x();
  fix.lon_deg = geo.y();
  fix.alt_m = geo.z();
  fix.speed_m_s = speed;
  fix.course_deg = course;
  tf.error_east_m = reported.x() - tf.true_east_m;
  tf.error_north_m = reported.y() - tf.true_north_m;
  last_course = course;
  last_gga = EncodeGga(fix);
  last_rmc = EncodeRmc(fix);
  lines.push_back({gga_ns, Stream::kGps, last_gga});
  if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, last_rmc});
  if (!o.gps_rmc) fix.speed_m_s = fix.course_deg = kNaN;  // as the log holds it: GGA only
  sim->drive.gps.push_back(fix);
  last_sent = fix;
  have_last = true;
  sim->fixes.push_back(tf);
}

// Step 2. The GPS fixes and their log lines, from the truth.
void SimulateGps(const SimulatorOptions& o, const LocalFrame& frame, SimulatedDrive* sim) {
  SimulationSummary& sum = sim->summary;
  const int n = static_cast<int>(sim->truth.size());
  const double dt = 1.0 / o.imu_rate_hz;
  GpsReceiver rx(o);
  const double gdt = 1.0 / o.gps_rate_hz;
  const double t_end = o.start_unix_s + (n - 1) * dt;
  double drop_t0 = kNaN, drop_t1 = kNaN;
  if (o.gps_dropout_start_fraction >= 0 && o.gps_dropout_s > 0) {
    drop_t0 = o.start_unix_s + o.gps_dropout_start_fraction * o.duration_s;
    drop_t1 = drop_t0 + o.gps_dropout_s;
    sum.gps_dropouts_s.push_back({drop_t0, std::min(drop_t1, t_end)});
  }
  const int n_fix = static_cast<int>(std::floor((t_end - o.start_unix_s) * o.gps_rate_hz + 1e-9));
  for (int j = 1; j <= n_fix; ++j) {
    const double t_fix = o.start_unix_s + j * gdt;
    if (j > 1) {
      rx.wander_e.Step(gdt);
      rx.wander_n.Step(gdt);
      rx.wander_u.Step(gdt);
      rx.hdop_gm.Step(gdt);
    }
    TruthFix tf;
    const FixDraw d = DrawFix(o, sim->truth, dt, t_fix, &rx, &tf);
    SendFix(o, frame, j, gdt, drop_t0, drop_t1, d, tf, &rx, sim);
  }
  sum.gps_fixes = static_cast<int>(sim->fixes.size());
}

// Step 3. The truth's calibration keys and the drive's summary.
void SummarizeTruth(const SimulatorOptions& o, const Route& route, const SlowErrors& slow,
                    SimulatedDrive* sim) {
  SimulationSummary& sum = sim->summary;
  const int n = static_cast<int>(sim->truth.size());
  const double dt = 1.0 / o.imu_rate_hz;
  const double bg_sum = slow.bg_sum, ba_sum = slow.ba_sum, sa = o.velocity_scale;
  Calibration& c = sim->calibration;
  c.hard_iron_gauss = o.hard_iron_gauss;
  c.soft_iron = o.soft_iron;
  c.heading_offset_deg = o.declination_deg + o.mount_yaw_deg;
  c.gyro_bias_rad_s = bg_sum / n;
  c.accel_bias_m_s2 = ba_sum / n;
  c.velocity_scale = sa;
  c.x_c_m = o.x_c_m;
  c.gps_time_offset_s = o.gps_latency_s;
  c.gps_antenna_x_m = o.gps_antenna_x_m;

  const TruthEpoch& last = sim->truth.back();
  sum.duration_s = last.t_s - sim->truth.front().t_s;
  sum.distance_m = last.distance_m;
  sum.end_to_start_m = std::hypot(last.east_m, last.north_m);
  for (const TruthEpoch& e : sim->truth) {
    sum.max_speed_m_s = std::max(sum.max_speed_m_s, e.speed_m_s);
    sum.max_grade_deg = std::max(sum.max_grade_deg, std::fabs(e.grade_rad) / kDeg);
  }
  const double t_rel_end = (n - 1) * dt;
  for (double t : route.corner_t) sum.loop_turns += t <= t_rel_end;
  for (double t : route.light_t) sum.light_stops += t < t_rel_end;
  sum.stops = route.speed.CountStops(3.0, t_rel_end);
}

}  // namespace

SimulatedDrive Simulate(const SimulatorOptions& o) {
  SimulatedDrive sim;
  sim.options = o;
  SimulationSummary& sum = sim.summary;

  bool complete = false;
  const Route route = FitRoute(o, &complete);
  sum.loop_complete = complete;
  sum.loop_scale = route.scale;
  sum.circles = o.circles;
  sum.loop_start_s = o.start_unix_s + route.loop_t0;

  const LocalFrame frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m);
  const int n = std::max(1, static_cast<int>(std::llround(o.duration_s * o.imu_rate_hz)) + 1);
  const SlowErrors slow = SimulateImu(o, route, frame, n, &sim);
  SimulateGps(o, frame, &sim);
  std::vector<LogLine>& lines = sim.drive.lines;
  std::stable_sort(lines.begin(), lines.end(),
                   [](const LogLine& x, const LogLine& y) { return x.t_ns < y.t_ns; });
  SummarizeTruth(o, route, slow, &sim);

  sim.drive.sources = {"simulate"};
  char origin[160];
  std::snprintf(origin, sizeof origin,
                "navfuse simulate --seed %llu (synthetic drive with known truth)",
                static_cast<unsigned long long>(o.seed));
  sim.drive.origin = {origin};
  sim.drive.mag_units_found = "gauss";
  return sim;
}

}  // namespace navfuse
