// Accuracy and 1-sigma coverage of the smoother on simulated drives with known truth.
//   smoother_accuracy [--seeds N] [--first S] [--duration S] [--noise default|free|planar]
//                     [--timeline 1]  (per 60 s: smoother position RMS against truth, GPS error)
//                     [--sim NAME=VALUE]...  (a SimulatorOptions field, SetSimulatorField's list)
// Prints per seed: estimate - truth and (estimate - truth) / sigma for every global parameter,
// heading and position RMS against truth; then the coverage (|z| < 3) over all seeds and how
// many seeds meet each of issue 6's targets (and the all-else-known fits' count beside them).
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "estimator/classical/mag_calibration.h"
#include "estimator/common/numeric.h"
#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/smoother.h"
#include "factors/magnetometer_factor.h"

using namespace navfuse;

namespace {

Eigen::Matrix2d NormalisedH(const Eigen::Matrix3d& s) {
  Eigen::Matrix2d a = s.topLeftCorner<2, 2>();
  return a / std::sqrt(a.determinant());
}
// The calibration the field itself gives: hard iron (x, y), horizontal soft iron and D fitted
// by the smoother's magnetometer factor, with the same weights, to noise-free raw samples of
// the true field (environment included) for the true heading and tilt. What is left of its
// error is what the drive's field cannot tell; the smoother's own is compared with it.
struct FieldOnlyFit {
  Eigen::Vector2d hard_iron_err = Eigen::Vector2d::Zero();
  double heading_offset_err_deg = 0;
  double soft_iron_rel = 0;  // relative Frobenius error of the normalised horizontal block
};
FieldOnlyFit FitFieldAlone(const SimulatedDrive& sim, const SmootherOptions& so) {
  const Calibration& t = sim.calibration;
  const Eigen::Matrix3d s_inv = t.soft_iron.inverse();
  const double b_h =
      sim.options.field_gauss * std::cos(sim.options.inclination_deg * kDeg);  // gauge B_h = 1
  std::array<double, 3> hb = {t.hard_iron_gauss.x(), t.hard_iron_gauss.y(), t.hard_iron_gauss.z()};
  const Eigen::Matrix3d sg = t.soft_iron / b_h;
  std::array<double, 3> sh = {sg(0, 0), sg(0, 1), sg(1, 1)};
  std::array<double, 3> sv = {sg(0, 2), sg(1, 2), sg(2, 2)};
  double d = t.heading_offset_deg * kDeg;
  ceres::Problem pr;
  std::deque<double> heading;  // grows at the back without moving the blocks already added
  for (size_t k = 0; k < sim.truth.size(); k += 8) {
    const TruthEpoch& e = sim.truth[k];
    MagnetometerSample m;
    m.mag_gauss = s_inv * e.mag_gauss + t.hard_iron_gauss;
    m.roll_rad = e.roll_rad;
    m.pitch_rad = e.pitch_rad;
    heading.push_back(e.heading_rad);
    // The smoother's weights (their common scale does not move this fit).
    const double var = MagnetometerKnotVariance(so, e.speed_m_s, 1.0);
    pr.AddResidualBlock(MagnetometerFactor::Create(m, 1.0, Eigen::Matrix2d::Identity() * var),
                        nullptr, &heading.back(), hb.data(), sh.data(), sv.data(), &d);
    pr.SetParameterBlockConstant(&heading.back());
  }
  pr.SetParameterBlockConstant(sv.data());
  pr.SetManifold(hb.data(), new ceres::SubsetManifold(3, {2}));
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &pr, &summary);
  FieldOnlyFit f;
  f.hard_iron_err = Eigen::Vector2d(hb[0], hb[1]) - t.hard_iron_gauss.head<2>();
  f.heading_offset_err_deg = std::remainder(d / kDeg - t.heading_offset_deg, 360.0);
  Eigen::Matrix3d fitted = t.soft_iron;
  fitted(0, 0) = sh[0];
  fitted(0, 1) = fitted(1, 0) = sh[1];
  fitted(1, 1) = sh[2];
  const Eigen::Matrix2d th = NormalisedH(t.soft_iron);
  f.soft_iron_rel = (NormalisedH(fitted) - th).norm() / th.norm();
  return f;
}

// x_c from the lateral accelerometer alone, every other quantity known: the measured a_y
// minus the true specific force (x_c's part included) is bias + noise; regressed on the true
// yaw acceleration (with an intercept), its slope is the error of an x_c fitted to this
// drive's accelerometer with the truth for everything else. Unweighted (as the smoother) and
// weighted by the simulated noise (optimal for it).
struct LateralOnlyFit {
  double x_c_err_m = 0, x_c_err_weighted_m = 0;
  double x_c_err_smoother_speed_m = kNaN;  // with the smoother's V in omega V (r given)
};
LateralOnlyFit FitLateralAlone(const SimulatedDrive& sim, const SmootherResult* r = nullptr) {
  const SimulatorOptions& o = sim.options;
  const double accel_white = o.accel_noise_mg_rthz * 1e-3 * kGravity * std::sqrt(o.imu_rate_hz);
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero(), aw = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero(), bw = Eigen::Vector3d::Zero(),
                  bs = Eigen::Vector3d::Zero();
  size_t i = 0;
  for (const TruthEpoch& e : sim.truth) {
    if (!e.sent) continue;
    if (i >= sim.drive.imu.size()) break;
    const double y = sim.drive.imu[i++].accel_m_s2.y() - e.force_m_s2.y();
    if (std::fabs(e.speed_m_s) < 0.5) continue;  // the smoother's lateral factor too
    const Eigen::Vector3d x(e.yaw_accel_rad_s2, 1.0, 0.0);
    const double vib = o.vibration_idle_m_s2 + o.vibration_per_speed_m_s2 * e.speed_m_s;
    const double w = 1.0 / (accel_white * accel_white + vib * vib);
    a += x * x.transpose();
    b += x * y;
    aw += w * x * x.transpose();
    bw += w * x * y;
    if (r != nullptr) bs += x * (y - e.rate_rad_s.z() * (SpeedAt(*r, e.t_s) - e.speed_m_s));
  }
  a(2, 2) = aw(2, 2) = 1.0;
  LateralOnlyFit f;
  f.x_c_err_m = a.ldlt().solve(b)[0];
  f.x_c_err_weighted_m = aw.ldlt().solve(bw)[0];
  if (r != nullptr) f.x_c_err_smoother_speed_m = a.ldlt().solve(bs)[0];
  return f;
}

// The IMU's pitch error (its pitch minus the truth's), deg: the plain mean over the drive, the
// level the accel bias is solved against, and its mean weighted by the yaw rate squared, the
// level the gyro's tilt regression (EstimateTiltCorrection) sees.
struct AhrsPitchError {
  double mean_deg = 0, turn_weighted_deg = 0;
};
AhrsPitchError MeasureAhrsPitchError(const SimulatedDrive& sim) {
  double sum = 0, sw = 0, swe = 0;
  size_t i = 0, n = 0;
  for (const TruthEpoch& e : sim.truth) {
    if (!e.sent) continue;
    if (i >= sim.drive.imu.size()) break;
    const double err = sim.drive.imu[i++].pitch_rad - e.pitch_rad;
    const double w = e.rate_rad_s.z() * e.rate_rad_s.z();
    sum += err;
    ++n;
    sw += w;
    swe += w * err;
  }
  AhrsPitchError a;
  a.mean_deg = sum / std::max<size_t>(1, n) / kDeg;
  a.turn_weighted_deg = sw > 0 ? swe / sw / kDeg : kNaN;
  return a;
}

// --sim NAME=VALUE: the simulator's double fields that the flags above do not reach, and laps.
bool SetSimulatorField(const std::string& kv, SimulatorOptions* o) {
  const size_t eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string name = kv.substr(0, eq);
  if (name == "laps") {  // the one int field: times round the city loop
    char* end = nullptr;
    o->laps = static_cast<int>(std::strtol(kv.c_str() + eq + 1, &end, 10));
    return end != kv.c_str() + eq + 1 && *end == '\0' && o->laps >= 1;
  }
  const struct {
    const char* name;
    double* field;
  } fields[] = {
      {"accel_noise_mg_rthz", &o->accel_noise_mg_rthz},
      {"vibration_idle_m_s2", &o->vibration_idle_m_s2},
      {"vibration_per_speed_m_s2", &o->vibration_per_speed_m_s2},
      {"accel_bias_walk_m_s2_rts", &o->accel_bias_walk_m_s2_rts},
      {"gyro_bias_walk_rad_s_rts", &o->gyro_bias_walk_rad_s_rts},
      {"road_camber_deg", &o->road_camber_deg},
      {"hill_grade_deg", &o->hill_grade_deg},
      {"roll_per_lateral_accel_deg", &o->roll_per_lateral_accel_deg},
      {"pitch_per_accel_deg", &o->pitch_per_accel_deg},
      {"mount_roll_deg", &o->mount_roll_deg},
      {"mount_pitch_deg", &o->mount_pitch_deg},
      {"mount_yaw_deg", &o->mount_yaw_deg},
      {"x_c_m", &o->x_c_m},
      {"velocity_scale", &o->velocity_scale},
      {"gps_antenna_x_m", &o->gps_antenna_x_m},
      {"lateral_accel_max_m_s2", &o->lateral_accel_max_m_s2},
      {"gps_speed_sigma_m_s", &o->gps_speed_sigma_m_s},
      {"gps_latency_jitter_s", &o->gps_latency_jitter_s},
      {"max_speed_m_s", &o->max_speed_m_s},
      {"mag_environment_length_m", &o->mag_environment_length_m},
      {"mag_street_gauss", &o->mag_street_gauss},
      {"ahrs_pitch_per_accel_deg", &o->ahrs_pitch_per_accel_deg},
      {"ahrs_pitch_accel_time_s", &o->ahrs_pitch_accel_time_s},
      {"gyro_vibration_per_speed", &o->gyro_vibration_per_speed},
      {"gyro_bias_x_rad_s", &o->gyro_bias_x_rad_s},
      {"gyro_bias_y_rad_s", &o->gyro_bias_y_rad_s},
  };
  for (const auto& f : fields)
    if (name == f.name) {
      char* end = nullptr;
      *f.field = std::strtod(kv.c_str() + eq + 1, &end);
      return end != kv.c_str() + eq + 1 && *end == '\0';
    }
  return false;
}

// The command line: what to simulate and how many seeds, the simulator's overrides (negative
// or NaN: its default), the smoother's options by flag.
struct Args {
  int seeds = 4, first = 1;
  double duration = 600;
  std::string noise = "default";
  SmootherOptions so;
  double sim_white = -1, sim_wander = -1, sim_tau = -1, sim_env = -1, sim_ahrs = -1;
  int sim_dist = -1;
  bool timeline = false;
  double sim_outliers = -1, sim_frozen = -1, sim_dropout = -2;
  double sim_ahrs_pitch = kNaN, sim_ahrs_roll = kNaN;
  int sim_tilt_from_accel = -1;
  int sim_rmc = -1;            // 0: GGA only (no receiver speed and course), like the recordings
  double sim_gyro_scale = -1;  // scales every simulated gyro noise (white and vibration)
  std::vector<std::string> sim_set;  // --sim NAME=VALUE, applied after the other flags
};

// 0, or the exit code with the message printed.
// Setters for ParseArgs' flag tables: each reads the flag's value into its field.
using Setter = std::function<void(const char*)>;
Setter Double(double* x) {
  return [x](const char* v) { *x = std::atof(v); };
}
Setter Int(int* x) {
  return [x](const char* v) { *x = std::atoi(v); };
}
Setter Bool(bool* x) {
  return [x](const char* v) { *x = std::atoi(v) != 0; };
}
Setter Text(std::string* x) {
  return [x](const char* v) { *x = v; };
}
Setter Append(std::vector<std::string>* x) {
  return [x](const char* v) { x->emplace_back(v); };
}

// The flags that set the run and the simulated drives.
std::map<std::string, Setter> RunFlags(Args* a) {
  return {
      {"--seeds", Int(&a->seeds)},
      {"--first", Int(&a->first)},
      {"--duration", Double(&a->duration)},
      {"--noise", Text(&a->noise)},
      {"--sim-gps-white", Double(&a->sim_white)},
      {"--sim-gps-wander", Double(&a->sim_wander)},
      {"--sim-gps-tau", Double(&a->sim_tau)},
      {"--sim-mag-env", Double(&a->sim_env)},
      {"--sim-mag-disturbances", Int(&a->sim_dist)},
      {"--sim-ahrs-noise", Double(&a->sim_ahrs)},
      {"--sim-gps-outliers", Double(&a->sim_outliers)},
      {"--sim-gps-frozen", Double(&a->sim_frozen)},
      {"--sim-gps-dropout-at", Double(&a->sim_dropout)},
      {"--sim-ahrs-pitch-bias", Double(&a->sim_ahrs_pitch)},
      {"--sim-ahrs-roll-bias", Double(&a->sim_ahrs_roll)},
      {"--sim-gyro-noise-scale", Double(&a->sim_gyro_scale)},
      {"--sim-ahrs-tilt-from-accel", Int(&a->sim_tilt_from_accel)},
      {"--timeline", Bool(&a->timeline)},
      {"--sim-rmc", Int(&a->sim_rmc)},
      {"--sim", Append(&a->sim_set)},
  };
}

// The flags that set SmootherOptions fields.
std::map<std::string, Setter> SmootherFlags(SmootherOptions* o) {
  return {
      {"--knot", Double(&o->knots.knot_interval_s)},
      {"--gps-white", Double(&o->noise.gps_white_sigma_m)},
      {"--gps-wander", Double(&o->noise.gps_wander_sigma_m)},
      {"--gps-tau", Double(&o->noise.gps_wander_tau_s)},
      {"--lateral", Double(&o->noise.lateral_noise_m_s2_rts)},
      {"--accel", Double(&o->noise.accel_noise_m_s_rts)},
      {"--gyro", Double(&o->noise.gyro_noise_rad_rts)},
      {"--mag", Double(&o->noise.mag_sigma_1s_rad)},
      {"--accel-bias-walk", Double(&o->noise.accel_bias_walk_m_s2_rts)},
      {"--gyro-bias-walk", Double(&o->noise.gyro_bias_walk_rad_s_rts)},
      {"--velocity-scale-prior", Double(&o->priors.velocity_scale_prior_sigma)},
      {"--kinematics", Double(&o->noise.kinematics_noise_m_rts)},
      {"--rate-window", Double(&o->knots.yaw_rate_fit_half_window_s)},
      {"--lat-adapt", Bool(&o->adapt.adapt_lateral_noise)},
      {"--eiv-ratio", Bool(&o->knots.yaw_accel_ratio_from_samples)},
      {"--accel-s-a", Bool(&o->knots.accel_noise_scales_with_s_a)},
      {"--lat-adapt-min", Double(&o->adapt.lateral_adapt_min)},
      {"--walk-adapt", Bool(&o->adapt.adapt_accel_bias_walk)},
      {"--mag-adapt", Bool(&o->adapt.adapt_mag_noise)},
      {"--accel-arm-is-x-c", Bool(&o->model.accel_x_arm_is_x_c)},
      {"--vertical-iron", Bool(&o->model.estimate_vertical_iron)},
      {"--vertical-coupling", Bool(&o->model.estimate_vertical_coupling)},
      {"--vertical-soft-prior", Double(&o->priors.vertical_soft_iron_prior_rel)},
      {"--transient-sigmas", Double(&o->adapt.mag_transient_reject_sigmas)},
      {"--transient-extend", Double(&o->adapt.mag_transient_extend_sigmas)},
      {"--transient-pad", Double(&o->adapt.mag_transient_pad_s)},
      {"--reject-transients", Bool(&o->adapt.reject_mag_transients)},
      {"--gps-velocity", Bool(&o->model.use_gps_velocity)},
      {"--walk-ratio", Double(&o->adapt.accel_walk_adapt_ratio)},
      {"--gyro-pitch-tau", Double(&o->model.gyro_pitch_tau_s)},
      {"--tilt-accel-time", Double(&o->model.tilt_pitch_accel_time_s)},
      {"--pitch-drift-min-stop", Double(&o->marginals.pitch_drift_min_stop_s)},
      {"--baseline-init", Bool(&o->init.initialise_from_baseline)},
  };
}

int ParseArgs(int argc, char** argv, Args* a) {
  std::map<std::string, Setter> flags = RunFlags(a);
  flags.merge(SmootherFlags(&a->so));
  for (int i = 1; i + 1 < argc; i += 2) {
    const auto it = flags.find(argv[i]);
    if (it == flags.end()) {
      std::fprintf(stderr, "unknown %s\n", argv[i]);
      return 2;
    }
    it->second(argv[i + 1]);
  }
  return 0;
}

// The simulator's options for one seed: the flags' overrides, then --sim NAME=VALUE, then the
// noise preset. False (printed) on an unknown --sim name.
bool SimulatorFor(const Args& a, int seed, SimulatorOptions* out) {
  SimulatorOptions& o = *out;
  o.seed = seed;
  o.duration_s = a.duration;
  if (a.sim_white >= 0) o.gps_white_sigma_m = a.sim_white;
  if (a.sim_wander >= 0) o.gps_wander_sigma_m = a.sim_wander;
  if (a.sim_tau > 0) o.gps_wander_tau_s = a.sim_tau;
  if (a.sim_env >= 0) o.mag_environment_gauss = a.sim_env;
  if (a.sim_dist >= 0) o.mag_disturbances = a.sim_dist;
  if (a.sim_ahrs >= 0) o.ahrs_noise_deg = a.sim_ahrs;
  if (a.sim_outliers >= 0) o.gps_outlier_probability = a.sim_outliers;
  if (std::isfinite(a.sim_ahrs_pitch)) o.ahrs_pitch_bias_deg = a.sim_ahrs_pitch;
  if (std::isfinite(a.sim_ahrs_roll)) o.ahrs_roll_bias_deg = a.sim_ahrs_roll;
  if (a.sim_rmc >= 0) o.gps_rmc = a.sim_rmc != 0;
  if (a.sim_tilt_from_accel >= 0) o.ahrs_tilt_from_accel = a.sim_tilt_from_accel != 0;
  if (a.sim_gyro_scale >= 0) {
    o.gyro_noise_deg_s_rthz *= a.sim_gyro_scale;
    o.gyro_vibration_rad_s *= a.sim_gyro_scale;
    o.gyro_vibration_per_speed *= a.sim_gyro_scale;
    o.gyro_z_vibration_per_speed *= a.sim_gyro_scale;
  }
  if (a.sim_frozen >= 0) o.gps_frozen_probability = a.sim_frozen;
  if (a.sim_dropout > -2) o.gps_dropout_start_fraction = a.sim_dropout;
  for (const std::string& kv : a.sim_set)
    if (!SetSimulatorField(kv, &o)) {
      std::fprintf(stderr, "--sim %s: not NAME=VALUE with a known NAME\n", kv.c_str());
      return false;
    }
  if (a.noise == "free") o = NoiseFreeOptions(o);
  if (a.noise == "planar") o = PlanarOptions(NoiseFreeOptions(o));
  if (a.noise == "planar-noisy") o = PlanarOptions(o);
  return true;
}

// The smoothed track against the truth, and the good fixes' error and wander; per minute with
// timeline (printed).
struct TrackErrors {
  double heading_rms_deg = 0, position_rms_m = 0, speed_rms_m_s = 0, gps_rms_m = 0,
         wander_rms_m = 0;
};
TrackErrors CompareTrack(const SimulatedDrive& sim, const SmootherResult& r, double duration,
                         bool timeline) {
  double h2 = 0, p2 = 0, g2 = 0, wd2 = 0, v2 = 0;
  int n = 0, ng = 0, nv = 0;
  const double t_first = sim.truth.front().t_s;
  const int bins = static_cast<int>(duration / 60.0) + 1;
  std::vector<double> bin_p2(bins, 0.0), bin_g2(bins, 0.0), bin_w2(bins, 0.0);
  std::vector<int> bin_n(bins, 0), bin_ng(bins, 0);
  std::vector<double> bin_along(bins, 0.0), bin_cross(bins, 0.0);
  for (const TruthEpoch& e : sim.truth) {
    if (e.t_s < r.knots.front().t_s || e.t_s > r.knots.back().t_s) continue;
    const double dh = std::remainder(HeadingAt(r, e.t_s) - e.heading_rad, 2 * M_PI);
    const Eigen::Vector2d d = PositionAt(r, e.t_s) - TruthEnu(e, r.frame);
    const double d2 = d.squaredNorm();
    h2 += dh * dh;
    p2 += d2;
    if (e.speed_m_s > 0.5) {
      v2 += std::pow(SpeedAt(r, e.t_s) - e.speed_m_s, 2);
      ++nv;
    }
    ++n;
    const int b = std::clamp(static_cast<int>((e.t_s - t_first) / 60.0), 0, bins - 1);
    bin_p2[b] += d2;
    ++bin_n[b];
    // Along / across the direction of travel (heading clockwise from north, ENU positions).
    const Eigen::Vector2d fwd(std::sin(e.heading_rad), std::cos(e.heading_rad));
    bin_along[b] += d.dot(fwd);
    bin_cross[b] += fwd.x() * d.y() - fwd.y() * d.x();
  }
  for (const TruthFix& f : sim.fixes) {
    if (f.kind != FixKind::kGood) continue;
    g2 += f.error_east_m * f.error_east_m + f.error_north_m * f.error_north_m;
    wd2 += f.wander_east_m * f.wander_east_m + f.wander_north_m * f.wander_north_m;
    ++ng;
    const int b = std::clamp(static_cast<int>((f.fix_utc_s - t_first) / 60.0), 0, bins - 1);
    bin_g2[b] += f.error_east_m * f.error_east_m + f.error_north_m * f.error_north_m;
    bin_w2[b] += f.wander_east_m * f.wander_east_m + f.wander_north_m * f.wander_north_m;
    ++bin_ng[b];
  }
  if (timeline)
    for (int b = 0; b < bins; ++b)
      if (bin_n[b] > 0)
        std::printf(
            "  t %4d-%4d s  smoother %.2f m (mean along %+.2f, left %+.2f)  GPS good fixes %.2f "
            "m (wander %.2f m, %d)\n",
            60 * b, 60 * (b + 1), std::sqrt(bin_p2[b] / bin_n[b]), bin_along[b] / bin_n[b],
            bin_cross[b] / bin_n[b], std::sqrt(bin_g2[b] / std::max(1, bin_ng[b])),
            std::sqrt(bin_w2[b] / std::max(1, bin_ng[b])), bin_ng[b]);
  TrackErrors t;
  t.heading_rms_deg = std::sqrt(h2 / n) / kDeg;
  t.position_rms_m = std::sqrt(p2 / n);
  t.speed_rms_m_s = std::sqrt(v2 / std::max(1, nv));
  t.gps_rms_m = std::sqrt(g2 / std::max(1, ng));
  t.wander_rms_m = std::sqrt(wd2 / std::max(1, ng));
  return t;
}

// One estimate's error against the truth and its sigma.
struct ErrorRow {
  const char* name;
  double err, sigma;
};

// Every estimate the smoother reports a sigma for, against the simulated truth.
std::vector<ErrorRow> ErrorRows(const SimulatorOptions& o, const SimulatedDrive& sim,
                                const SmootherResult& r) {
  const Calibration& t = sim.calibration;
  const Calibration& c = r.calibration;
  const Calibration& s = r.sigma;
  const Eigen::Matrix2d eh = NormalisedH(c.soft_iron), th = NormalisedH(t.soft_iron);
  return {
      {"hard_x_G", c.hard_iron_gauss.x() - t.hard_iron_gauss.x(), s.hard_iron_gauss.x()},
      {"hard_y_G", c.hard_iron_gauss.y() - t.hard_iron_gauss.y(), s.hard_iron_gauss.y()},
      {"soft_xx", eh(0, 0) - th(0, 0), s.soft_iron(0, 0)},
      {"soft_xy", eh(0, 1) - th(0, 1), s.soft_iron(0, 1)},
      {"soft_yy", eh(1, 1) - th(1, 1), s.soft_iron(1, 1)},
      {"D_deg", std::remainder(c.heading_offset_deg - t.heading_offset_deg, 360.0),
       s.heading_offset_deg},
      {"s_a", c.velocity_scale - t.velocity_scale, s.velocity_scale},
      {"x_c_m", c.x_c_m - t.x_c_m, s.x_c_m},
      {"b_g", c.gyro_bias_rad_s - t.gyro_bias_rad_s, s.gyro_bias_rad_s},
      {"tau_s", c.gps_time_offset_s - t.gps_time_offset_s, s.gps_time_offset_s},
      {"b_a", c.accel_bias_m_s2 - t.accel_bias_m_s2, s.accel_bias_m_s2},
      {"x_a_m", c.gps_antenna_x_m - t.gps_antenna_x_m, s.gps_antenna_x_m},
      {"mount_yaw_deg", r.mount_yaw_deg - o.mount_yaw_deg, r.mount_yaw_sigma_deg},
  };
}

// Issue 6's targets, per seed: the smoother's, and the all-else-known fits' (the field alone,
// the lateral accel alone with the true speed), which say what the data itself allows.
struct Targets {
  int heading = 0, position = 0, soft = 0, hard_x = 0, hard_y = 0, d = 0, s_a = 0, x_c = 0;
  int all = 0;
};

// Counts into *met the targets one seed's smoother meets (rows as ErrorRows gives them).
void CountTargets(const TrackErrors& te, double soft_rel, const std::vector<ErrorRow>& rows,
                  Targets* met) {
  const bool ok[] = {
      te.heading_rms_deg <= 1.0,
      te.position_rms_m <= 1.5,
      soft_rel <= 0.01,
      std::fabs(rows[0].err) <= 0.003,
      std::fabs(rows[1].err) <= 0.003,
      std::fabs(rows[5].err) <= 0.5,
      std::fabs(rows[6].err) <= 0.005,
      std::fabs(rows[7].err) <= 0.02,
  };
  int* const counts[] = {&met->heading, &met->position, &met->soft, &met->hard_x,
                         &met->hard_y,  &met->d,        &met->s_a,  &met->x_c};
  bool all = true;
  for (size_t i = 0; i < std::size(ok); ++i) {
    *counts[i] += ok[i];
    all = all && ok[i];
  }
  met->all += all;
}

// One seed's diagnostics after its rows: the smoother's notes on the magnetometer, accel and
// levelling, the field alone, the field residual, the IMU's pitch error and the lateral accel
// alone; the all-else-known fits' targets counted into *fit.
void PrintSeedDiagnostics(const SimulatorOptions& o, const SimulatedDrive& sim,
                          const SmootherOptions& so, SmootherResult* r, Targets* fit) {
  for (const std::string& note : r->notes)
    if (note.find("magnetometer:") != std::string::npos || note.find("accel:") == 0 ||
        note.find("levelled") != std::string::npos)
      std::printf("  %s\n", note.c_str());
  // The field alone, without the transients the smoother leaves out (the other random streams
  // do not change when one is turned off).
  SimulatorOptions od = o;
  od.mag_disturbances = 0;
  const FieldOnlyFit field = FitFieldAlone(Simulate(od), so);
  std::printf(
      "  the field alone (all else known): hard_x %+.5f  hard_y %+.5f  D %+.3f deg  soft iron "
      "%.4f\n",
      field.hard_iron_err.x(), field.hard_iron_err.y(), field.heading_offset_err_deg,
      field.soft_iron_rel);
  const FieldResidualStats& fr = r->field_residual;
  std::printf(
      "  the field residual: %.4f G along, %.4f G across magnetic north (sill %.4f G, "
      "nugget %.4f G), correlated over %.0f m of road\n",
      fr.sd_along_gauss, fr.sd_across_gauss, std::sqrt(fr.sill_gauss2), std::sqrt(fr.nugget_gauss2),
      fr.correlation_m);
  const AhrsPitchError ahrs = MeasureAhrsPitchError(sim);
  std::printf(
      "  the IMU's pitch error: %+.3f deg mean, %+.3f deg weighted by the yaw rate squared (g "
      "x their difference %+.4f m/s^2)\n",
      ahrs.mean_deg, ahrs.turn_weighted_deg,
      kGravity * (ahrs.turn_weighted_deg - ahrs.mean_deg) * kDeg);
  const LateralOnlyFit lateral = FitLateralAlone(sim, r);
  std::printf(
      "  the lateral accel alone (all else known): x_c %+.4f m (noise-weighted %+.4f, with "
      "the smoother's speed %+.4f)\n",
      lateral.x_c_err_m, lateral.x_c_err_weighted_m, lateral.x_c_err_smoother_speed_m);
  fit->soft += field.soft_iron_rel <= 0.01;
  fit->hard_x += std::fabs(field.hard_iron_err.x()) <= 0.003;
  fit->hard_y += std::fabs(field.hard_iron_err.y()) <= 0.003;
  fit->d += std::fabs(field.heading_offset_err_deg) <= 0.5;
  fit->x_c += std::fabs(lateral.x_c_err_m) <= 0.02;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const int code = ParseArgs(argc, argv, &a)) return code;
  SmootherOptions& so = a.so;
  so.marginals.compute_trajectory_sigma = false;
  int inside = 0, total = 0;
  std::vector<std::string> names;
  std::vector<double> z2, e2;
  int runs = 0;
  Targets met, fit;
  for (int seed = a.first; seed < a.first + a.seeds; ++seed) {
    SimulatorOptions o;
    if (!SimulatorFor(a, seed, &o)) return 2;
    const SimulatedDrive sim = Simulate(o);
    SmootherResult r;
    const Status st = SmoothDrive(sim.drive, so, nullptr, nullptr, &r);
    if (!st.ok()) {
      std::printf("seed %d: %s\n", seed, st.message().c_str());
      continue;
    }
    const std::vector<ErrorRow> rows = ErrorRows(o, sim, r);
    const Eigen::Matrix2d eh = NormalisedH(r.calibration.soft_iron),
                          th = NormalisedH(sim.calibration.soft_iron);
    const double soft_rel = (eh - th).norm() / th.norm();
    const TrackErrors te = CompareTrack(sim, r, a.duration, a.timeline);
    std::printf(
        "seed %d  %s it=%d solve=%.2fs  heading_rms=%.3f deg  pos_rms=%.2f m  "
        "(gps good-fix rms %.2f m, their wander %.2f m)  soft iron rel Frobenius %.4f  "
        "speed_rms=%.3f m/s (moving)  lateral density %.3f m/s^2 s^1/2\n",
        seed, r.termination.c_str(), r.iterations, r.solve_s, te.heading_rms_deg, te.position_rms_m,
        te.gps_rms_m, te.wander_rms_m, soft_rel, te.speed_rms_m_s, r.lateral_noise_m_s2_rts);
    if (names.empty())
      for (const ErrorRow& row : rows) names.push_back(row.name);
    z2.resize(rows.size(), 0.0);
    e2.resize(rows.size(), 0.0);
    ++runs;
    for (size_t i = 0; i < rows.size(); ++i) {
      const double z = rows[i].err / rows[i].sigma;
      z2[i] += z * z;
      e2[i] += rows[i].err * rows[i].err;
      std::printf("  %-9s err %+11.5f  sigma %10.5f  z %+6.2f%s\n", rows[i].name, rows[i].err,
                  rows[i].sigma, z, std::fabs(z) < 3 ? "" : "  <-- outside 3 sigma");
      ++total;
      inside += std::fabs(z) < 3;
    }
    PrintSeedDiagnostics(o, sim, so, &r, &fit);
    CountTargets(te, soft_rel, rows, &met);
    std::fflush(stdout);
  }
  for (size_t i = 0; i < names.size(); ++i)
    std::printf("  %-9s RMS error %.5f  RMS z %.2f\n", names[i].c_str(), std::sqrt(e2[i] / runs),
                std::sqrt(z2[i] / runs));
  std::printf("coverage: %d / %d inside 3 sigma (%.1f%%)\n", inside, total,
              100.0 * inside / std::max(1, total));
  std::printf(
      "issue 6 targets met, seeds of %d: heading %d  position %d  soft iron %d  hard x %d  hard "
      "y %d  D %d  s_a %d  x_c %d  (every target: %d)\n",
      runs, met.heading, met.position, met.soft, met.hard_x, met.hard_y, met.d, met.s_a, met.x_c,
      met.all);
  std::printf(
      "  the all-else-known fits (what the data allows): soft iron %d  hard x %d  hard y %d  D "
      "%d  x_c %d\n",
      fit.soft, fit.hard_x, fit.hard_y, fit.d, fit.x_c);
  return 0;
}
