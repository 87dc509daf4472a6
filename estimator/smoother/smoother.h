// The factor-graph smoother (DESIGN.md "The factor graph"): one Ceres problem over the whole
// drive that solves hard and soft iron, heading offset, gyro and accel bias, velocity scale,
// lever arm x_c, GPS-IMU time offset and the trajectory together, with marginal 1-sigma.
//
// States: knots every knot_interval_s (5 Hz) carry heading psi, forward speed V and position
// [east, north]; the 40 Hz IMU is integrated between knots. Gyro z and accel x biases are
// random walks on bias knots every bias_knot_interval_s. Every per-knot sigma is a density
// scaled with the knot interval, so the knot rate changes cost, not answers.
//
// Magnetometer scale gauge: inside the solve B_h = 1 (S carries the field strength, h is
// dimensionless). On output S is renormalised to the project's convention (horizontal 2x2
// block of determinant 1, as estimator/mag_calibration.h) and B_h is reported in gauss.
// The horizontal block of S is symmetric (a rotation part would be the same thing as D). b_z
// and S_zz are estimated under priors: b_z from the dipole inclination at the first fix, S_zz
// = the horizontal scale; a car tilts a few degrees only, so their sigma stays close to the
// prior's. The coupling S_xz, S_yz is held at 0 (estimate_vertical_coupling): times the
// vertical field it is a constant horizontal offset that no drive can tell from b_xy (on
// 4-degree hills a 0.02 coupling moves the field by 0.0003 G), so b_xy is the effective centre
// b_xy + (S^-1)_hz B_z, the one heading needs and the one the circles calibration reports.
// Estimated under a 5% prior, the coupling let b_xy wander with the hills' few degrees of tilt
// (simulated: twice the hard-iron error of a fit knowing every other quantity, and a sigma
// of 0.025 G from that prior).
//
// Initial values come from the classical pipeline (SmootherInitialValues, which the job fills
// from the baseline on the same drive, with the prior's calibration or the circles found in the
// drive): its complementary-filter heading,
// aligned to GPS course by a slowly varying offset, its gyro bias between stops and its
// least-squares x_c; GPS-interpolated position and speed; the magnetometer calibration by
// linear least squares of the field against that heading. Without a baseline the smoother
// starts from its own de-biased gyro instead.
//
// Solve: Levenberg-Marquardt, then one re-weighted solve when the lateral residuals show a
// clearly different noise level than the option (adapt_lateral_noise) or the magnetometer
// residuals show transient fields (reject_mag_transients), and re-solves while the GPS-IMU
// time offset moves the GPS brackets.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/trajectory.h"
#include "estimator/smoother/field_residual.h"

namespace navfuse {

struct SmootherOptions {
  // --- states
  double knot_interval_s = 0.2;       // trajectory knots (IMU integrated between), s
  double bias_knot_interval_s = 2.0;  // gyro/accel bias knots, s

  // --- noise densities (sigma per knot = density * sqrt(dt) for increments, density /
  // sqrt(dt) for averages)
  double gyro_noise_rad_rts = 5e-4;      // heading increment, rad/sqrt(s) (ARW + model)
  double accel_noise_m_s_rts = 0.05;     // speed increment, m/s/sqrt(s) (vibration, grade)
  double lateral_noise_m_s2_rts = 0.15;  // a_y vs omega V + omegadot x_c, m/s^2 sqrt(s)
  double lateral_huber_sigmas = 3.0;     // Huber threshold on the whitened lateral residual
  // After the first solve the lateral density is set to what the residuals show (robust
  // scale of their block means: the errors are correlated over seconds), clamped to [min, max] x
  // lateral_noise_m_s2_rts, and the problem solved again.
  bool adapt_lateral_noise = true;
  double lateral_adapt_min = 0.25;
  double lateral_adapt_max = 1.0;       // never weaker than the density tuned on the real drives
  double lateral_adapt_block_s = 10.0;  // residual means over this span set the level, s
  // Changes smaller than this fraction are left alone: the level measured on real drives moves
  // by 2x between 2 s and 10 s blocks (their errors are not white), so a few tens of percent
  // is within what the measurement can tell.
  double lateral_adapt_deadband = 0.3;
  double kinematics_noise_m_rts = 0.1;     // position increment (slip, knot midpoint), m/sqrt(s)
  double gyro_bias_walk_rad_s_rts = 2e-4;  // rad/s per sqrt(s)
  double accel_bias_walk_m_s2_rts = 5e-3;  // m/s^2 per sqrt(s) (grade when pitch unused)
  // After the first solve the accel-velocity residuals, as means over accel_walk_adapt_block_s,
  // show how much slow error (the VN-100's pitch, grade) the bias walk left in them: their
  // density there over accel_noise_m_s_rts is the ratio R. Simulated drives stay below 0.5
  // (0.3-0.45 where printed; their accel has no slow error beyond the bias walk); the four
  // recordings give 1.0-1.3, and their speed scale differed between the halves of a drive by
  // 2-3.5% against a sigma of about 1% (bench/smoother_real --halves). Above
  // accel_walk_adapt_ratio the walk is raised by (R / ratio)^2, at most accel_walk_adapt_max
  // times, and the drive solved again. The square is a choice: it puts the recordings at
  // 0.021-0.032 m/s^2 sqrt(s), where a scan of fixed walks (0.005-0.1) had their best outages
  // (0.05 and up lost shrirag10). The outage RMS went from 4.4-5.3 m to 3.1-4.9 m and the
  // halves' s_a to within 2 sigma (BENCHMARKS.md).
  bool adapt_accel_bias_walk = true;
  double accel_walk_adapt_block_s = 10.0;
  double accel_walk_adapt_ratio = 0.5;
  double accel_walk_adapt_max = 8.0;
  // Magnetometer: its errors last for minutes, so it is weighted for its correlated error:
  // heading-equivalent 1-sigma of one second of data (rad), scaled to the knot interval.
  double mag_sigma_1s_rad = 0.3;
  // ...at this speed. The errors are fixed to places (rebar, parked cars, the car's own field
  // seen along the road), not to time: below this speed a knot's weight falls with the
  // distance it covers, so a stop (one place, one error) does not count as minutes of
  // independent data. The floor keeps some weight for the time-varying part while standing.
  double mag_reference_speed_m_s = 8.0;  // m/s
  double mag_min_speed_m_s = 1.0;        // m/s
  double mag_cauchy_sigmas = 2.0;        // Cauchy scale on the whitened magnetometer residual
  // Transient fields (a passing truck, a bridge, rails) last seconds and are far larger than
  // the field's slow error, yet small against the weight that error gives each knot, so the
  // Cauchy loss never sees them. The field residual of every knot is measured in gauss, at the
  // initial values before the first solve and, when the drive is solved again anyway (the
  // lateral noise, the time offset), once more at the solution; spans above reject_sigmas x
  // its robust scale (grown while above extend_sigmas, widened by pad_s; the threshold at
  // least min_gauss) lose their magnetometer factor. A span longer than max_s is not a
  // transient (a place, or the calibration) and is kept; so is everything when more than
  // max_fraction of the knots would go. The check costs no solve of its own (one cost 50% more
  // time on the 1 h drive).
  bool reject_mag_transients = true;
  double mag_transient_reject_sigmas = 4.0;
  double mag_transient_extend_sigmas = 2.0;
  double mag_transient_pad_s = 0.5;
  double mag_transient_max_s = 20.0;
  double mag_transient_min_gauss = 0.005;  // the threshold never below this (noise-free data)
  double mag_transient_max_fraction = 0.1;
  // GPS error = white (per-axis sigma = gps_white_sigma_m * HDOP; HDOP missing:
  // default_hdop; Huber beyond huber_sigmas) + a Gauss-Markov wander (sigma, tau) on wander
  // knots: a puck's error lasts for minutes, and a white model would make the trajectory follow
  // it. Looser than what the recorded pucks show (0.15 m x HDOP white, 1 m / 100 s wander; see
  // SimulatorOptions): frozen and held fixes, multipath jumps and the interpolation to the fix
  // time add to it, and the measured values gave no better positions on simulated drives.
  double gps_white_sigma_m = 1.0;
  double gps_default_hdop = 1.2;
  double gps_huber_sigmas = 2.0;
  double gps_wander_sigma_m = 2.0;
  double gps_wander_tau_s = 100.0;
  double gps_wander_knot_interval_s = 5.0;
  // The receiver's own velocity ($GPRMC/$GPVTG speed and course: Doppler, free of the
  // position's wander) where the drive has it: per-axis sigma = gps_velocity_sigma_m_s * HDOP,
  // Huber beyond gps_huber_sigmas. Left out below gps_velocity_min_speed_m_s, where receivers
  // hold the course or pin the speed to 0. Differenced fixes are never used this way (the
  // positions already say it).
  bool use_gps_velocity = true;
  double gps_velocity_sigma_m_s = 0.1;
  double gps_velocity_min_speed_m_s = 1.0;
  // The time offset moves the receiver velocity's fix time along the trajectory's acceleration
  // over this many knot intervals either side of the fix's bracket (GpsVelocityFactor). With
  // the slope between the bracket's two knots tau converged only linearly: 13 and 18
  // iterations on the simulated 1 h and 2 h drives, against 10 and 11. The brackets follow tau
  // at every re-solve for the noise levels, and force one where tau is further than
  // time_offset_rebracket_s from them (the step is first order).
  int gps_velocity_span_knots = 1;
  double time_offset_rebracket_s = 0.05;
  // The GPS antenna's distance x_a ahead of the rear axle (GpsPositionFactor,
  // GpsVelocityFactor): on the recordings the GPS course leads the heading in turns as an
  // antenna 1.3-1.6 m ahead would (bench/smoother_real). Under a weak prior; false: held at 0,
  // the antenna over the axle.
  bool estimate_antenna_arm = true;
  double antenna_x_prior_m = 1.0;
  double antenna_x_prior_sigma_m = 2.0;
  // The accel bias is reported against the gyro's level (level_from_gyro, where the tilt
  // correction is applied; its sigma times g is added), else against the IMU's own pitch, and
  // its reported sigma then includes this 1-sigma of that pitch's bias (times g), which no
  // drive can separate from b_a.
  double attitude_bias_sigma_deg = 0.3;

  // --- stationary detection (all, over a centred window)
  double stationary_window_s = 1.0;         // s
  double stationary_gyro_rad_s = 0.02;      // |mean yaw rate| below, rad/s
  double stationary_gyro_std_rad_s = 0.01;  // std of yaw rate below, rad/s
  double stationary_accel_std_m_s2 = 0.2;   // std of accel x and y below, m/s^2
  double stationary_gps_speed_m_s = 0.5;    // GPS speed below (where a fix is near), m/s
  double min_stationary_s = 2.0;            // shorter still stretches are not stops, s
  // Where no fix is near, a still knot must also have slowed to below this by accel x's count
  // from the fixes either side (a smooth road at cruise can be as quiet as idling), m/s.
  double stationary_gap_speed_m_s = 3.0;
  double zero_velocity_sigma_m_s = 0.01;       // tight V = 0 at stationary knots, m/s
  double stationary_heading_sigma_rad = 1e-4;  // heading held per knot interval, rad

  // Initial values from the classical pipeline (RunBaseline: gyro bias between stops,
  // complementary-filter heading, lateral x_c); false, or where it fails: the smoother's own
  // (gyro aligned to GPS course, constant gyro bias, the x_c prior).
  bool initialise_from_baseline = true;

  // --- model switches
  // Yaw rate at each knot from a local quadratic fit over +-this span (for the yaw
  // acceleration of the lateral factor), s.
  double yaw_rate_fit_half_window_s = 0.3;
  // The yaw acceleration is differenced from the measured rate, so the gyro noise is in the
  // lateral factor's regressor and would shrink x_c (by 3 cm on 20-minute simulated drives).
  // With this on, each lateral residual is whitened by sqrt(sigma^2 + x_c^2 var(wdot)), the
  // variance of wdot from the fit weights and the samples' white noise, measured over
  // +-yaw_rate_noise_window_s: the least-squares profile of the lateral factor with wdot a
  // latent variable (Deming regression), consistent where the plain form is not.
  bool yaw_accel_errors_in_variables = true;
  double yaw_rate_noise_window_s = 2.0;  // s
  // The two variances' ratio from the samples: a_y's white noise measured as the yaw rate's
  // (second differences over the same window), not the lateral density, which weighs the
  // factor and is a floor on simulated drives (lateral_accel_factor.h). After the first solve
  // the knots' error variance is compared with it and, where larger (slow errors: the
  // recordings show 1.9-4.7x), the ratio takes the knots' own. On simulated 40-minute drives
  // with half the road vibration x_c was 3.8 cm short on average without it (seeds 2-5), 1.5
  // with it; on the recordings it moves x_c by 0.2-3 cm.
  bool yaw_accel_ratio_from_samples = true;
  // Much of the accel-velocity factor's noise is accel x's own (vibration), which s_a scales:
  // its share rho of sigma^2, measured from the samples' scatter like a_y's, goes into the
  // factor (accel_velocity_factor.h). Without it s_a is short by var(noise) / var(A) (errors in
  // variables): by 0.49% on average on simulated 40-minute drives with long straights at
  // 15 m/s, 0.16% with it; 0.13% and 0.07% on the 10-minute drives (seeds 1-12).
  bool accel_noise_scales_with_s_a = true;
  // Across an IMU gap (no samples for most of a knot interval) heading and speed follow loose
  // random walks: a car turns at up to ~0.5 rad/s and changes speed by ~2 m/s in a few seconds.
  double gap_heading_walk_rad_rts = 0.3;  // rad/sqrt(s)
  double gap_speed_walk_m_s_rts = 1.0;    // m/s/sqrt(s)
  // A sample stands for at most this long on each side (real stamps jitter up to ~0.15 s).
  double max_sample_hold_s = 0.25;  // s
  bool use_imu_attitude = true;     // VN-100 roll/pitch: Euler yaw rate, gravity in a_x and a_y
  // The gyro's pitch instead of the IMU's, for gravity in a_x and for levelling the
  // magnetometer (0: the IMU's own): the Euler pitch rate integrated, held to the IMU's pitch
  // over this time constant (a zero-phase complementary filter), s. The VN-100's pitch follows
  // the car's acceleration in part (its accelerometer is its gravity reference; the four
  // recordings' pitch minus the gyro's follows V_dot low-passed over 12-32 s, at about 2 deg
  // per m/s^2), and s_a, the time offset and the antenna arm absorb it. With 30 s the
  // recordings' s_a came out 1.005-1.012 instead of 1.019-1.035, tau 0.15-0.2 s and x_a 0.6-0.85
  // m lower, and the accel residuals quieter (the adapted bias walk 0.009-0.024 against
  // 0.021-0.031); the outage RMS the same at equal walks (mean 3.65 against 3.70 m). A
  // simulated VN-100 with that pitch (SimulatorOptions::ahrs_pitch_per_accel_deg 2) shows the
  // same with the IMU's pitch: s_a 1.9% RMS high, tau 0.10 s and x_a 0.52 m off (6-8 sigma),
  // hard x 0.002 G; with the gyro's, s_a 0.49% RMS, tau 0.006 s, x_a 0.04 m, hard x 0.0013 G.
  // Off by default: the adapted walk then falls below what the recordings' outages like (mean
  // 4.11 against 3.78 m; accel_walk_adapt_ratio 0.35 gave 3.67), and on the default simulated
  // drives, whose AHRS pitch is the truth's, the integrated gyro y vibration costs s_a (0.35 ->
  // 0.51% RMS, seeds 1-12). BENCHMARKS.md, "The VN-100's pitch under acceleration".
  double gyro_pitch_tau_s = 0.0;
  // The magnetometer levelled, and the Euler yaw rate taken, with the IMU's roll/pitch shifted to
  // the gyro's (EstimateTiltCorrection). Gravity is removed with the IMU's own roll/pitch: its
  // accelerometer's bias is in both and cancels.
  bool level_from_gyro = true;
  bool estimate_time_offset = true;
  bool estimate_vertical_iron = true;       // b_z, S_xz, S_yz, S_zz under priors; else held
  bool estimate_vertical_coupling = false;  // S_xz, S_yz under that prior too, else held at 0

  // --- priors (weak; explicit factors)
  double x_c_prior_m = 1.0;  // dashboard mount: about 1 m ahead of the rear axle
  double x_c_prior_sigma_m = 2.0;
  // The centripetal term of accel x (the accel-velocity factor's omega^2 arm): the rigid planar
  // car has x_c there too (DESIGN.md), and true holds it to x_c. On the recordings, with the
  // default bias walk, that term's arm came out -0.2..4.2 m between the halves of one drive
  // where the lateral factor's x_c agreed, and tied to it pulled x_c by up to 0.6 m. Most of
  // that was slow accel error the walk could not carry (adapt_accel_bias_walk); with the
  // walk raised the arm is within 1-3 sigma of x_c and tying it moves x_c by 0.02 m, the
  // outage RMS by 0.05-0.17 m. On simulated drives accel x adds nothing to x_c (1.45 against
  // 1.49 cm RMS). false: its own arm, under the x_c prior.
  bool accel_x_arm_is_x_c = false;
  double velocity_scale_prior_sigma = 0.1;
  double time_offset_prior_sigma_s = 1.0;
  double lateral_bias_prior_sigma_m_s2 = 0.5;
  double inclination_sigma_deg = 5.0;          // dipole-model dip error, for the b_z prior
  double vertical_soft_iron_prior_rel = 0.05;  // sigma of S_xz, S_yz, S_zz / horizontal scale
  // With a calibration prior (calibration.json from a circles run): its hard iron with at
  // least this sigma, gauss (a calibration carries over to a drive only partly).
  double calibration_prior_min_sigma_gauss = 0.01;

  // --- solver
  int max_iterations = 60;
  int num_threads = 2;
  double function_tolerance = 1e-9;
  // Converged, too, once a step lowers the cost (half the sum of squared whitened residuals)
  // by less than this: every parameter is then within about sqrt(2 x 0.001) = 0.045 sigma of
  // the optimum, however long the drive (a relative test asks more of a longer one). It came
  // in while the time offset converged only linearly (before gps_velocity_span_knots) and
  // still ends each solve's last small steps.
  double cost_tolerance = 1e-3;
  // The first solve stops at this cost change when its residuals are to set the lateral noise
  // and the accel bias walk (adapt_*). The levels they give move by under 0.3% from there to
  // the optimum (simulated 1 h and 2 h drives); the next solve, on those levels, starts where
  // it stopped and converges to cost_tolerance (on the same problem when neither level
  // changed). It saved 5-7 of 18-24 iterations.
  double adapt_cost_tolerance = 1.0;
  // Levenberg-Marquardt's first trust region (Ceres' default 1e4). Its damping, diag(J^T J) /
  // radius, held back the first steps of each solve along the poorly determined directions
  // (time offset and antenna arm, GPS wander), most in the re-solve, which starts near the
  // optimum: 7-9 iterations there against 3-8. The radius still shrinks where a step fails.
  double initial_trust_region_radius = 1e8;
  bool compute_covariance = true;        // marginal 1-sigma of the global parameters
  bool compute_trajectory_sigma = true;  // per-knot 1-sigma (selected inversion)

  // GPS fixes whose receive time falls in these [start, end] spans (Unix s) are left out
  // (the outage evaluation).
  std::vector<std::pair<double, double>> gps_excluded_s;
};

// Initial values from the classical pipeline, on the drive's time axis. The job fills them
// (estimator/jobs); the smoother knows no baseline code.
struct SmootherInitialValues {
  std::vector<double> t_s;              // Unix s
  std::vector<double> gyro_bias_rad_s;  // gyro z bias between the stops, rad/s
  std::vector<double> heading_rad;      // complementary-filter heading (wrapped), rad
  double x_c_m = kNaN;                  // least-squares lever arm, m
  // Non-empty when there are none (the baseline failed): the note the result then carries,
  // and the smoother starts from its own de-biased gyro.
  std::string missing_note;
};

// Optional prior from a circles-run calibration (calibration.json keys).
struct SmootherPrior {
  Calibration calibration;
  Calibration sigma;  // zero or NaN entries: defaults
};

struct SmootherProgress {
  std::string stage;  // "solve", "re-solve" (noise re-weighted or time offset moved), "covariance"
  int iteration = 0;
  double cost = 0;
  double elapsed_s = 0;
};
using SmootherProgressCallback = std::function<void(const SmootherProgress&)>;

struct SmootherKnot {
  double t_s = 0;  // Unix s, IMU receive-time axis
  double east_m = 0, north_m = 0;
  double heading_rad = 0;  // unwrapped
  double speed_m_s = 0;
  double gyro_bias_rad_s = 0, accel_bias_m_s2 = 0;
  bool stationary = false;
  // The magnetometer's field residual at the solution, along magnetic north and 90 deg
  // clockwise of it (gauss; NaN without magnetometer data), and whether its factor was used
  // (false where left out as a transient field).
  double field_along_gauss = kNaN, field_across_gauss = kNaN;
  bool mag_used = false;
  double sigma_east_m = kNaN, sigma_north_m = kNaN, sigma_heading_rad = kNaN,
         sigma_speed_m_s = kNaN;
};

struct SmootherResult {
  LocalFrame frame{0.0, 0.0};
  std::vector<SmootherKnot> knots;
  FieldResidualStats field_residual;     // the magnetometer's residual along the road
  Calibration calibration;               // S normalised (horizontal det 1)
  Calibration sigma;                     // 1-sigma (NaN where not computed)
  double horizontal_field_gauss = kNaN;  // B_h in the normalised gauge
  double lateral_bias_m_s2 = 0, lateral_bias_sigma_m_s2 = kNaN;
  // accel x's centripetal arm (options.accel_x_arm_is_x_c false; else x_c), m
  double accel_x_arm_m = kNaN, accel_x_arm_sigma_m = kNaN;
  double lateral_noise_m_s2_rts = kNaN;    // the lateral density used (after adaptation)
  double accel_bias_walk_m_s2_rts = kNaN;  // the accel bias walk used (after adaptation)
  Calibration initial;                     // the initial values (classical pipeline)
  // Solver report.
  int iterations = 0;
  double wall_s = 0, solve_s = 0, covariance_s = 0;
  std::string termination;
  bool converged = false;
  double initial_cost = 0, final_cost = 0;
  int num_parameters = 0, num_residuals = 0;
  size_t gps_used = 0, gps_excluded = 0, stationary_knots = 0;
  size_t gps_velocity_used = 0;        // fixes whose receiver velocity entered (GpsVelocityFactor)
  std::string sigma_method;            // how the 1-sigma were obtained
  bool gps_longitude_flipped = false;  // the GPS track mirrored the gyro's turns: lon negated
  std::vector<std::string> notes;
};

// Solves the drive. prior and initial may be null (no initial values: the smoother's own).
// progress may be empty.
Status RunSmoother(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result);

// The solution as trajectory.csv rows: DESIGN columns, then sigma_east_m, sigma_north_m,
// sigma_heading_deg, sigma_speed_m_s, gyro_bias_rad_s, accel_bias_m_s2, stationary,
// field_along_gauss, field_across_gauss, mag_used (SmootherKnot).
Trajectory SmootherTrajectory(const SmootherResult& r);

// The magnetometer factor's per-axis variance (gauge B_h = 1) for a knot interval of dt_s at
// this speed: mag_sigma_1s_rad^2 / dt_s, times mag_reference_speed_m_s / max(mag_min_speed_m_s,
// |speed|) below the reference speed (mag_reference_speed_m_s says why).
double MagnetometerKnotVariance(const SmootherOptions& o, double speed_m_s, double dt_s);

// Position of the solution at time t (Unix s, IMU axis), linear between knots.
Eigen::Vector2d PositionAt(const SmootherResult& r, double t_s);
// Heading (rad, unwrapped) at t.
double HeadingAt(const SmootherResult& r, double t_s);
// Where the GPS antenna was at t_s: PositionAt plus calibration.gps_antenna_x_m along the
// heading.
Eigen::Vector2d AntennaPositionAt(const SmootherResult& r, double t_s);
// Forward speed at t_s (m/s), linear between knots, clamped to the ends.
double SpeedAt(const SmootherResult& r, double t_s);

// --- GPS-outage evaluation: re-solve with GPS removed in windows, compare with the removed
// fixes.
struct OutageOptions {
  double length_s = 60.0;
  double period_s = 180.0;
  double margin_s = 10.0;  // GPS kept at least this long after the last window, s
};

struct OutageWindow {
  double start_s = 0, end_s = 0;  // Unix s
  size_t fixes = 0;               // removed fixes compared
  double distance_m = 0;          // GPS path length through the window
  double rms_m = kNaN, max_m = kNaN, percent_of_distance = kNaN;           // smoother
  double dr_rms_m = kNaN, dr_max_m = kNaN, dr_percent_of_distance = kNaN;  // dead reckoning
};

struct OutageResult {
  std::vector<OutageWindow> windows;
  double rms_m = kNaN, max_m = kNaN, mean_percent = kNaN;
  double dr_rms_m = kNaN, dr_max_m = kNaN, dr_mean_percent = kNaN;
  std::string dead_reckoning_method;
  SmootherResult solution;  // the re-solve without the removed fixes
};

// Windows [t0 + i P - L, t0 + i P] for i = 1, 2, ... (t0 the first fix) that end margin_s before
// the last fix.
std::vector<std::pair<double, double>> OutageWindows(const Drive& drive,
                                                     const OutageOptions& options);

// Dead reckoning through a window, for the comparison: a track (t, east, north) from another
// estimator; it is started at the smoother's position at the window start and only its
// displacement is used. May be empty (then dr_* stay NaN).
struct DeadReckoningTrack {
  std::vector<double> t_s, east_m, north_m;
};

Status EvaluateOutages(const Drive& drive, const SmootherOptions& options,
                       const SmootherPrior* prior, const SmootherInitialValues* initial,
                       const OutageOptions& outage, const DeadReckoningTrack& dead_reckoning,
                       const SmootherProgressCallback& progress, OutageResult* result);

// True when the GPS track is the mirror image of the gyro's turns (a recording whose
// longitudes lost their sign); RunSmoother then negates the longitudes itself.
bool GpsLongitudeLooksFlipped(const Drive& drive);

// Distance from the last position to the first, m.
double ReturnToStartError(const SmootherResult& r);

}  // namespace navfuse
