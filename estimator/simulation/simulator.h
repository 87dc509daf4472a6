// Simulator: a synthetic VN-100 + GPS-puck drive with known truth (issue 3).
//
// The drive: a rest, `circles` circles of circle_radius_m at circle_speed_m_s (calibration
// "donuts"), a pause, then a closed city loop of 11 smooth turns, stops at lights and hills,
// ending at rest where the loop began (a few tens of metres from the very start). The loop's
// straights are scaled so that the whole drive lasts duration_s; a duration too short for the
// loop cuts the drive at duration_s.
//
// Frames and conventions (DESIGN.md): navigation frame NED for attitude (heading psi clockwise
// from true north), ENU for positions (origin = origin_lat/lon/alt). Car frame: x forward, y
// right, z down; the reference point is the middle of the rear axle (no side slip there). The
// IMU sits x_c_m ahead of it and is rotated from the car frame by R_mount =
// Rz(-mount_yaw) Ry(mount_pitch) Rx(mount_roll). Truth pitch/roll are those of the IMU frame.
//
// Physics, rigid body, per IMU epoch (V forward speed of the reference point, body rates
// w = [p, q, r] of the car, r ~ psi_dot):
//   f_car = [V_dot - (q^2 + r^2) x_c,  r V + r_dot x_c + p q x_c,  -q V - q_dot x_c + p r x_c]
//           + [g sin(theta), -g sin(phi) cos(theta), -g cos(phi) cos(theta)]
//   f_imu = R_mount^T f_car,  w_imu = R_mount^T w.
// On a flat road with no mount tilt this is exactly the DESIGN model: a_x = V_dot - w^2 x_c +
// g sin(theta), a_y = w V + w_dot x_c. Car pitch = road grade + pitch_per_accel * V_dot (squat
// and dive); car roll = road camber - roll_per_lateral_accel * (w V) (leaning out of turns).
//
// Sensor models (what is written to the log):
//   accel x:  a_x = (f_imu,x + b_a(t)) / s_a + vibration + white, i.e. s_a a_x - b_a = f_imu,x
//             (noise aside), so the DESIGN factor
//               V_{k+1} - V_k = (s_a a_x,k - b_a + w_k^2 x_c - g sin(theta_k)) dt
//             holds with TRUTH.json velocity_scale = s_a and accel_bias_m_s2 = mean of b_a(t).
//   accel y, z: f + constant bias + vibration + white (unit scale).
//   gyro:     w_imu + bias + white + vibration; the z bias is constant + random walk
//             (TRUTH.json gyro_bias_rad_s = its mean over the drive).
//   mag:      m_raw = S^-1 (m_true + environment + disturbance) + b + white, with m_true the Earth
//   field
//             (declination, inclination, field_gauss) rotated into the IMU frame; so the
//             DESIGN correction S (m_raw - b) gives back the true body field (|.| = field_gauss).
//             heading_offset_deg D = declination + mount_yaw: magnetic heading = psi - D.
//   yaw/pitch/roll fields: an uncalibrated onboard AHRS: yaw = psi + ahrs_yaw_offset +
//             A sin(psi + 40 deg) + random-walk drift + white; pitch/roll = truth + bias + white
//             (pitch + ahrs_pitch_per_accel_deg x V_dot low-passed, as the VN-100's).
//   GPS (antenna gps_antenna_x_m ahead of the rear axle): fix at whole seconds of UTC, received
//             gps_latency_s later (TRUTH.json gps_time_offset_s = gps_latency_s, the IMU being
//             stamped without latency). Error = Gauss-Markov wander (sigma, tau) + white
//             (gps_white_sigma_m x HDOP per axis), outliers, one dropout (no-fix sentences),
//             frozen repeats (the same sentences sent again), static hold while stopped.
// Every random source draws from its own stream of std::mt19937_64 seeded from `seed`, with
// our own uniform and Box-Muller normal, so a seed gives byte-identical output everywhere the
// same libm is used, and turning one noise off leaves the others unchanged.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/trajectory.h"

namespace navfuse {

// Every truth value and noise level. Datasheet units where datasheets give them (the unit is in
// the name); the simulator converts to SI. Defaults: VN-100 datasheet and a consumer GPS puck
// (BU-353 class), Boston, a dashboard mount.
struct SimulatorOptions {
  // --- run
  uint64_t seed = 1;
  double duration_s = 600.0;  // whole drive, s
  // Times round the city loop (its corners, lights and hills each lap); the loop is scaled so
  // that the laps fill duration_s. 1: one loop whose straights stretch with the duration.
  int laps = 1;
  double start_unix_s = 1711303200.0;  // first IMU epoch (2024-03-24 18:00:00 UTC), s
  double imu_rate_hz = 40.0;           // $VNYMR output rate
  double gps_rate_hz = 1.0;            // GGA+RMC rate
  double truth_csv_rate_hz = 0.0;      // truth trajectory.csv rows per s; 0: every IMU epoch

  // --- place and Earth field
  double origin_lat_deg = 42.3371;
  double origin_lon_deg = -71.0895;
  double origin_alt_m = 10.0;      // above mean sea level
  double declination_deg = -14.5;  // magnetic north west of true north
  double inclination_deg = 66.0;   // field dips below horizontal
  double field_gauss = 0.52;       // total Earth field

  // --- route
  int circles = 5;
  double circle_radius_m = 25.0;
  double circle_speed_m_s = 6.0;
  bool circles_clockwise = true;        // right-hand circles (gyro z > 0)
  double start_rest_s = 10.0;           // standing before the circles
  double pause_after_circles_s = 8.0;   // standing between circles and loop
  double end_rest_s = 10.0;             // standing after the loop
  double max_speed_m_s = 15.0;          // cap on the loop's cruise speeds
  double accel_max_m_s2 = 1.5;          // peak acceleration when speeding up
  double brake_max_m_s2 = 2.0;          // peak deceleration
  double turn_radius_m = 10.0;          // tightest radius inside a street turn
  double lateral_accel_max_m_s2 = 2.5;  // sets the speed through turns
  bool light_stops = true;              // stop at 4 lights on the loop (12-25 s each)
  double hill_grade_deg = 4.0;          // steepest road grade of the loop's 3 hills; 0: flat
  double road_camber_deg = 1.0;         // sigma of the road's cross slope (car roll)
  double road_camber_length_m = 100.0;  // its correlation length along the road

  // --- vehicle and mount (truth)
  double x_c_m = 1.2;            // IMU ahead of the rear axle
  double mount_roll_deg = -0.5;  // IMU frame relative to the car frame
  double mount_pitch_deg = 1.0;
  double mount_yaw_deg = 0.0;               // IMU x points this far left of forward; adds to D
  double pitch_per_accel_deg = 0.3;         // car pitch per m/s^2 of V_dot (squat/dive)
  double roll_per_lateral_accel_deg = 0.3;  // car roll per m/s^2 of lateral acceleration
  double gps_antenna_x_m = 0.0;             // GPS antenna ahead of the rear axle

  // --- gyro (VN-100: 0.0035 deg/s/sqrt(Hz), in-run bias stability 10 deg/h)
  double gyro_noise_deg_s_rthz = 0.0035;  // white noise density; sigma = density sqrt(rate)
  double gyro_bias_z_rad_s = 0.0015;      // turn-on bias of z (the one estimators solve for)
  double gyro_bias_x_rad_s = 0.0008;
  double gyro_bias_y_rad_s = -0.0006;
  // Random walk of the z bias: between the datasheet's stability and what real drives show
  // between stops (docs/decisions.md).
  double gyro_bias_walk_rad_s_rts = 1e-5;  // rad/s per sqrt(s)
  double gyro_vibration_rad_s = 0.0005;    // engine vibration sigma at idle, all axes
  // Road-induced body rates grow with speed; about x and y they rock the body on its suspension,
  // an angle that stays bounded (MeasureImu).
  double gyro_vibration_per_speed = 0.0012;    // x, y: extra sigma, rad/s per m/s
  double gyro_z_vibration_per_speed = 0.0003;  // z: extra sigma, rad/s per m/s

  // --- accelerometer (VN-100: 0.14 mg/sqrt(Hz))
  double accel_noise_mg_rthz = 0.14;  // white noise density
  double velocity_scale = 1.02;       // s_a (see header comment); 2%, above the datasheet's 0.1%,
                                      // so an estimator has something to find
  double accel_bias_x_m_s2 = 0.05;    // b_a at the start
  double accel_bias_walk_m_s2_rts = 1e-4;  // random walk of b_a, m/s^2 per sqrt(s)
  double accel_bias_y_m_s2 = -0.03;
  double accel_bias_z_m_s2 = 0.04;
  double vibration_idle_m_s2 = 0.04;        // engine idle vibration sigma (x, y; z x1.2)
  double vibration_per_speed_m_s2 = 0.025;  // extra sigma per m/s of speed (road roughness)

  // --- magnetometer (VN-100: 1.5 mG RMS); hard/soft iron like a car's
  double mag_noise_gauss = 0.0015;                                       // white sigma per axis
  Eigen::Vector3d hard_iron_gauss = Eigen::Vector3d(0.16, 0.08, -0.22);  // b
  // S. No horizontal-vertical coupling (S_xz = S_yz = 0) by default: no drive can tell its
  // constant share of the raw field from b_xy, so the truth b stays recoverable
  // (docs/decisions.md; mag_calibration_test turns coupling on).
  Eigen::Matrix3d soft_iron = (Eigen::Matrix3d() << 1.04, 0.03, 0.0,  //
                               0.03, 0.95, 0.0,                       //
                               0.0, 0.0, 1.01)
                                  .finished();
  int mag_disturbances = 6;             // transient fields on the loop (cars, bridges)
  double mag_disturbance_gauss = 0.08;  // their peak magnitude
  double mag_disturbance_s = 5.0;       // their length
  // The urban field varies with place (rebar, parked cars): a random field along the road,
  // so it is constant while the car stands and correlated over metres while it drives.
  double mag_environment_gauss = 0.01;     // sigma per axis
  double mag_environment_length_m = 40.0;  // correlation length along the road
  // A field each street holds from one turn to the next (tram lines, buildings' steel, a street's
  // own calibration residue), blended across the turn: the recordings' field residual has such a
  // part, 0.005-0.013 G across the heading (BENCHMARKS.md, "A street's own field"). Sigma per
  // NED axis, gauss; 0: none, so that the drive's iron and D stay as recoverable as the
  // environment above leaves them.
  double mag_street_gauss = 0.0;

  // --- onboard AHRS fields of $VNYMR
  double ahrs_yaw_offset_deg = -102.0;        // reported yaw - psi (real drives: -102, -71)
  double ahrs_yaw_error_amplitude_deg = 3.0;  // heading-dependent error (uncalibrated iron)
  double ahrs_yaw_drift_deg_rts = 0.3;        // random walk of the yaw error, deg per sqrt(s)
  double ahrs_noise_deg = 0.05;               // white sigma of yaw, pitch, roll
  // The VN-100 levels with its own accelerometer, so its roll/pitch carry that accelerometer's
  // x/y bias: pitch + b_x/g, roll - b_y/g (AhrsTiltBiasRad), as the recordings show
  // (docs/decisions.md).
  bool ahrs_tilt_from_accel = true;
  double ahrs_pitch_bias_deg = 0.0;  // further bias on top of that
  double ahrs_roll_bias_deg = 0.0;
  // The AHRS's pitch error per m/s^2 of V_dot low-passed over ahrs_pitch_accel_time_s (0:
  // instantaneous): its accelerometer sees gravity tilt back under acceleration, by 1.7-2.3 deg
  // per m/s^2 over 16 s on the recordings (BENCHMARKS.md, "The VN-100's pitch under
  // acceleration"). 0: the truth's pitch.
  double ahrs_pitch_per_accel_deg = 2.0;
  double ahrs_pitch_accel_time_s = 16.0;

  // --- IMU timing
  double imu_jitter_s = 0.001;         // receive-time jitter sigma (clipped at 3 sigma)
  double imu_drop_probability = 1e-4;  // a sample never arrives

  // --- GPS puck. Per-axis error at HDOP h: wander (sigma, tau) + white (gps_white_sigma_m h):
  // about 1.0 m per axis, 1.4 m 2-D RMS at HDOP 1.1; the levels come from the recordings'
  // pucks (docs/decisions.md).
  double gps_latency_s = 0.19;         // receive time - fix time
  double gps_latency_jitter_s = 0.01;  // sigma, clipped at 3 sigma
  double gps_white_sigma_m = 0.15;     // per axis at HDOP 1, scaled by HDOP
  double gps_wander_sigma_m = 1.0;     // per axis, stationary sigma of the Gauss-Markov wander
  double gps_wander_tau_s = 100.0;
  double gps_vertical_factor = 1.6;  // vertical error sigma / horizontal
  double hdop_mean = 1.2;
  double hdop_sigma = 0.25;               // Gauss-Markov variation of HDOP (tau 120 s)
  double gps_outlier_probability = 0.01;  // per fix
  double gps_outlier_min_m = 15.0;        // outlier offset magnitude, uniform in [min, max]
  double gps_outlier_max_m = 60.0;
  double gps_dropout_start_fraction = 0.65;  // of duration_s; < 0: no dropout
  double gps_dropout_s = 35.0;               // no fix for this long (no-fix sentences are sent)
  double gps_frozen_probability = 0.005;     // per fix: the previous sentences are sent again
  bool gps_static_hold = true;               // the puck pins its position while stopped
  double gps_speed_sigma_m_s = 0.1;          // Doppler velocity error per axis
  bool gps_rmc = true;                       // send $GPRMC after each $GPGGA
  int gps_fix_quality = 1;
};

// The options with every random part zeroed (white noise, random walks, vibration, jitter,
// dropped samples, GPS errors and defects, AHRS drift, magnetic disturbances and environment),
// keeping the systematic truth (biases, scale, iron, offsets, latency, lever arm, mount, road
// camber).
SimulatorOptions NoiseFreeOptions(SimulatorOptions o);

// The bias of the simulated VN-100's (pitch, roll) against the true tilt at the start of the
// drive (rad): the accelerometer's (ahrs_tilt_from_accel) plus the further ahrs_*_bias_deg.
Eigen::Vector2d AhrsTiltBiasRad(const SimulatorOptions& o);
// Also a flat road without camber, no mount tilt and no body pitch/roll, so that the planar
// DESIGN model holds exactly.
SimulatorOptions PlanarOptions(SimulatorOptions o);

// Empty when usable, else what is wrong (one line).
std::string CheckSimulatorOptions(const SimulatorOptions& o);

// The truth at one IMU epoch (its true sampling time).
struct TruthEpoch {
  double t_s = 0;  // sampling time, Unix s (the IMU line is received at t_s + jitter)
  double east_m = 0, north_m = 0, up_m = 0;  // rear-axle middle, ENU about the origin
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  double distance_m = 0;        // along the road since the start
  double heading_rad = 0;       // psi, clockwise from true north, unwrapped
  double speed_m_s = 0;         // V
  double accel_m_s2 = 0;        // V_dot
  double yaw_rate_rad_s = 0;    // psi_dot
  double yaw_accel_rad_s2 = 0;  // psi_ddot
  double grade_rad = 0;         // road grade, uphill positive
  double pitch_rad = 0;         // IMU frame, nose up positive
  double roll_rad = 0;          // IMU frame, right side down positive
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();  // noise-free gyro, IMU frame
  Eigen::Vector3d force_m_s2 = Eigen::Vector3d::Zero();  // noise-free specific force, IMU
  Eigen::Vector3d mag_gauss = Eigen::Vector3d::Zero();   // true field (+ disturbance), IMU
  double gyro_bias_z_rad_s = 0;
  double accel_bias_x_m_s2 = 0;
  bool sent = true;  // false when the sample was dropped
};

enum class FixKind { kGood, kOutlier, kHeld, kFrozen, kNoFix };
const char* FixKindName(FixKind k);

// The truth position of e (rear axle) in another local frame, from its lat/lon: an estimator's
// frame is anchored at its first GPS fix, which is off the simulation origin by that fix's error.
Eigen::Vector2d TruthEnu(const TruthEpoch& e, const LocalFrame& frame);

// The truth behind each GPS epoch.
struct TruthFix {
  double fix_utc_s = 0;  // fix time (whole seconds), Unix s
  double receive_s = 0;  // GGA receive time
  FixKind kind = FixKind::kGood;
  double true_east_m = 0, true_north_m = 0;      // antenna
  double error_east_m = 0, error_north_m = 0;    // reported - true (in the sent sentence)
  double wander_east_m = 0, wander_north_m = 0;  // the wander part of the error
  double hdop = 0;
};

struct SimulationSummary {
  double duration_s = 0;
  double distance_m = 0;
  int circles = 0;
  int loop_turns = 0;  // street turns of the loop
  int light_stops = 0;
  int stops = 0;  // every standstill of 3 s or more, start and end included
  double max_speed_m_s = 0;
  double max_grade_deg = 0;
  double loop_scale = 0;       // the loop's size factor chosen to fit duration_s
  bool loop_complete = false;  // false when duration_s cut the loop
  double end_to_start_m = 0;   // last position to first
  double loop_start_s = 0;     // time the loop begins (after the circles), Unix s
  std::vector<std::pair<double, double>> gps_dropouts_s;  // [start, end], Unix s
  int gps_fixes = 0, gps_outliers = 0, gps_frozen = 0, gps_held = 0, gps_no_fix = 0;
  int imu_samples = 0, imu_dropped = 0;
};

struct SimulatedDrive {
  SimulatorOptions options;
  Calibration calibration;        // the truth under the DESIGN keys
  std::vector<TruthEpoch> truth;  // every IMU epoch
  std::vector<TruthFix> fixes;    // every GPS epoch
  SimulationSummary summary;
  // lines: the log in receive-time order; imu/gps: the samples as sent (before the sentences'
  // rounding); origin: the drive log's "# source:" line.
  Drive drive;
};

SimulatedDrive Simulate(const SimulatorOptions& options);

// Truth rows at truth_csv_rate_hz (every epoch when 0): DESIGN columns plus yaw_rate_rad_s,
// yaw_accel_rad_s2, accel_m_s2, grade_deg, pitch_deg, roll_deg, up_m, distance_m,
// gyro_bias_z_rad_s, accel_bias_x_m_s2.
Trajectory TruthTrajectory(const SimulatedDrive& sim);
// TRUTH.json: "calibration" (DESIGN keys), "noise" and "options" (every option), "origin",
// "earth_field", "drive" (summary), "gps_dropouts_s", "trajectory_csv".
nlohmann::json TruthToJson(const SimulatedDrive& sim, const std::string& trajectory_csv_name);
// "dir/truth.json" -> "dir/truth_trajectory.csv".
std::string TruthTrajectoryPathFor(const std::string& truth_json_path);
// Writes the drive log, TRUTH.json and the truth trajectory beside it.
Status WriteSimulation(const SimulatedDrive& sim, const std::string& log_path,
                       const std::string& truth_json_path);

}  // namespace navfuse
