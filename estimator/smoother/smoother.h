// The factor-graph smoother (DESIGN.md "The factor graph"): one Ceres problem over the whole
// drive solving hard and soft iron, the offset D, gyro and accel bias, velocity scale, lever
// arm x_c, GPS-IMU time offset, antenna arm and the trajectory together, with marginal 1-sigma.
//
// States: knots every knots.knot_interval_s carry psi, forward speed V and position [east,
// north]; the IMU is pre-integrated between knots (knot_increments.h). Gyro z and accel x
// biases are random walks on bias knots. Every per-knot sigma is a density scaled with the
// knot interval, so the knot rate changes cost, not answers.
//
// Magnetometer scale gauge: inside the solve B_h = 1 (S carries the field strength). On output
// S is renormalised to the project's convention (horizontal 2x2 block of determinant 1) and
// B_h is reported in gauss. The horizontal block of S is symmetric (a rotation part is D).
// b_z and S_zz are estimated under priors; the coupling S_xz, S_yz is held at 0
// (model.estimate_vertical_coupling): times the vertical field it is a constant horizontal
// offset no drive tells from b_xy, so b_xy is the effective centre heading needs, the one the
// circles calibration reports.
//
// Initial values come from the classical pipeline (SmootherInitialValues, filled by the job);
// without them the smoother starts from its own de-biased gyro. The drive arrives mended (a
// mirrored GPS track is put right by the job, estimator/screening/handedness.h).
//
// RunSmoother's steps, one file each: prepared_drive, knot_increments, stops, initial_state,
// problem_builder, solve, noise_adaptation (then a re-solve), solution, marginals; outages.cc
// re-solves with GPS removed in windows, held_blocks.cc holds blocks at another solve's values.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/step_times.h"
#include "estimator/common/trajectory.h"
#include "estimator/smoother/field_residual.h"
#include "estimator/smoother/gps_altitude.h"
#include "estimator/smoother/imu_rate_options.h"

namespace navfuse {

namespace smoother {
struct State;     // every parameter block's value (smoother_internal.h)
struct Prepared;  // the drive as the smoother's steps read it (smoother_internal.h)
}  // namespace smoother

// The smoother's options, one struct per step that reads it (RunSmoother's steps, smoother.cc).
// Every value is printed in summary.json's options (SmootherOptionsToJson) under its field's
// name. docs/decisions.md, "Smoother options", says why the less obvious defaults are what
// they are.

// Prepare the drive (prepared_drive.cc).
struct SmootherPrepareOptions {
  int min_imu_samples = 100;  // fewer usable IMU samples: no solve
  // Speed and course differenced from the neighbouring fixes (where the receiver gave none)
  // only across at most this span, s; longer spans cut corners.
  double gps_difference_max_span_s = 2.5;
  // ...and the course only above this speed, m/s: below it the fixes' noise is the course.
  double gps_difference_course_min_speed_m_s = 1.0;
};

// The knot grids and the knot increments (knot_increments.cc).
struct SmootherKnotOptions {
  double knot_interval_s = 0.2;             // trajectory knots (IMU integrated between), s
  double bias_knot_interval_s = 2.0;        // gyro/accel bias knots, s
  double gps_wander_knot_interval_s = 5.0;  // GPS wander knots, s (the wander lasts minutes)
  // A sample stands for at most this long on each side, s: real stamps jitter up to ~0.15 s,
  // and holding a turn rate across a longer gap invents a turn.
  double max_sample_hold_s = 0.25;
  // Yaw rate at each knot from a local quadratic fit over +-this span, s (for the lateral
  // factor's yaw acceleration: exact up to cubic change, and it averages the noise).
  double yaw_rate_fit_half_window_s = 0.3;
  int yaw_rate_fit_min_samples = 5;  // fewer in the span: their mean instead of the fit
  // Whiten each lateral residual by sqrt(sigma^2 + x_c^2 var(wdot)) (Deming regression): the
  // gyro noise in the differenced yaw acceleration would otherwise shrink x_c.
  bool yaw_accel_errors_in_variables = true;
  double yaw_rate_noise_window_s = 2.0;  // the samples' white noise measured over +-this, s
  int sample_noise_min_differences = 8;  // fewer second differences in it: no noise measured
  // The errors-in-variables ratio from a_y's own sample noise (and, after the first solve, the
  // knots' error where larger), not from the lateral density, which is a floor.
  bool yaw_accel_ratio_from_samples = true;
  // accel x's share rho of the accel-velocity factor's noise, scaled with s_a: without it s_a
  // comes out short by var(noise) / var(A) (errors in variables).
  bool accel_noise_scales_with_s_a = true;
  // An interval covered by samples for less than this fraction of dt is an IMU gap (loose
  // heading and speed walks instead of the IMU's factors).
  double gap_coverage_fraction = 0.25;
  // Intervals covered for at least this fraction measure the noise levels (adapt).
  double full_coverage_fraction = 0.9;
  // The accel and lateral factors' sigma at least the samples' own white noise carried into the
  // interval (sd c / sqrt(n) and sd / sqrt(n)): a sparse IMU's point samples alias vibration
  // that no density holds. Off as given (at 40 Hz the densities hold the samples' share, rho);
  // FollowImuRate (imu_rate_options.h) turns it on where it follows sparse samples. It also
  // leaves accel x's errors-in-variables share at 0 (the floor's scatter holds manoeuvres).
  bool sample_noise_floors_sigma = false;
};

// Find the stops (stops.cc): all of these, over a centred window.
struct SmootherStopOptions {
  double stationary_window_s = 1.0;         // s
  double stationary_gyro_rad_s = 0.02;      // |mean yaw rate| below, rad/s
  double stationary_gyro_std_rad_s = 0.01;  // std of yaw rate below, rad/s
  double stationary_accel_std_m_s2 = 0.2;   // std of accel x and y below, m/s^2
  double stationary_gps_speed_m_s = 0.5;    // GPS speed below (where a fix is near), m/s
  double min_stationary_s = 2.0;            // shorter still stretches are not stops, s
  int min_window_samples = 5;               // fewer samples in the window: not still
  double gps_near_s = 1.5;                  // a fix within this of the knot says slow or not, s
  // Where GPS says slow the IMU thresholds widen to this times the median of those knots
  // (engines and mounts idle differently), given at least min_slow_knots of them.
  double slow_threshold_factor = 1.5;
  int min_slow_knots = 10;
  // Where no fix is near, the vibration must be below this times the confirmed stops' median
  // idle (given at least min_slow_knots of them): smooth cruising can be as quiet as idling.
  // Without the rotation test also below stationary_accel_std_m_s2; with it, not (some
  // engines idle harder than that).
  double idle_vibration_factor = 2.0;
  // ...and the speed accel x integrates to from the fixes either side below this, m/s.
  double stationary_gap_speed_m_s = 3.0;
  // ...and the yaw and pitch rates' slow part (their std over rotation_window_s of the means
  // per knot interval) below this times the confirmed stops' median: some engines idle with as
  // much vibration as the road gives, but a standing car neither turns nor pitches. 0: no
  // rotation test (the vibration alone, below idle_vibration_factor and 0.2 m/s^2).
  double rotation_factor = 4.0;
  double rotation_window_s = 1.0;  // s
  // Fewer IMU samples than this per knot interval (the median): the rotation test does not widen
  // the vibration's limit (it stays below idle_vibration_factor x idle and 0.2 m/s^2). A knot's
  // mean of two samples keeps the engine's vibration, so the stops' median slow rotation is the
  // vibration's and cruising passes 4x it (10 Hz shrirag10: 100-190 knots of driving a phase
  // taken for stops in its outage windows).
  int rotation_min_samples_per_knot = 4;
};

// Initial values (initial_state.cc).
struct SmootherInitialOptions {
  // Start from the classical pipeline's values (SmootherInitialValues); false, or where they
  // are missing: the smoother's own (gyro aligned to GPS course, constant bias, x_c prior).
  bool initialise_from_baseline = true;
  double course_min_speed_m_s = 3.0;  // fixes slower than this give no course to align to, m/s
  // The heading's offset to GPS course: the median over +-this span, s (robust to course noise
  // at low speed; slow enough to leave the turns to the gyro).
  double course_offset_half_window_s = 30.0;
  int mag_fit_min_knots = 20;  // fewer knots with the magnetometer: start from the mean field
  // The linear fit is kept when its soft iron's axes are within this ratio (else a line, not
  // an ellipse, was seen).
  double mag_fit_min_axis_ratio = 0.2;
  double mag_fallback_radius_gauss = 0.2;  // the mean field's radius where none is seen, G
  // The baseline's x_c is taken when within this many prior sigma of the prior's value.
  double x_c_within_prior_sigmas = 2.0;
};

// Noise levels, one per factor family (problem_builder.cc). Densities: sigma per knot =
// density * sqrt(dt) for increments, density / sqrt(dt) for averages.
struct SmootherNoiseOptions {
  double gyro_noise_rad_rts = 5e-4;        // heading increment, rad/sqrt(s) (ARW + model)
  double accel_noise_m_s_rts = 0.05;       // speed increment, m/s/sqrt(s) (vibration, grade)
  double lateral_noise_m_s2_rts = 0.15;    // a_y vs omega V + omegadot x_c, m/s^2 sqrt(s)
  double kinematics_noise_m_rts = 0.1;     // position increment (slip, knot midpoint), m/sqrt(s)
  double gyro_bias_walk_rad_s_rts = 2e-4;  // rad/s per sqrt(s)
  // m/s^2 per sqrt(s): carries the accelerometer's bias drift, the pitch's error slower than
  // model.gyro_pitch_tau_s (the grade, without the IMU's pitch); adapt may raise it.
  double accel_bias_walk_m_s2_rts = 5e-3;
  // The magnetometer's heading-equivalent 1-sigma of one second of data, rad: its errors last
  // minutes, so it is weighted for its correlated error.
  double mag_sigma_1s_rad = 0.3;
  // ...at this speed, m/s: the errors are fixed to places, so below it a knot's weight falls
  // with the distance it covers (a stop is one place), down to mag_min_speed_m_s's.
  double mag_reference_speed_m_s = 8.0;
  double mag_min_speed_m_s = 1.0;  // m/s
  // GPS white error per axis = gps_white_sigma_m * HDOP (HDOP missing: gps_default_hdop), m;
  // looser than the pucks' own figure: held fixes and multipath add to it.
  double gps_white_sigma_m = 1.0;
  double gps_default_hdop = 1.2;
  // The GPS error's Gauss-Markov wander (sigma m, tau s): a puck's error lasts minutes, and a
  // white model would make the trajectory follow it.
  double gps_wander_sigma_m = 2.0;
  double gps_wander_tau_s = 100.0;
  double gps_velocity_sigma_m_s = 0.1;    // receiver velocity per axis, times HDOP, m/s (Doppler)
  double zero_velocity_sigma_m_s = 0.01;  // tight V = 0 at stationary knots, m/s
  double stationary_heading_sigma_rad = 1e-4;  // heading held per knot interval, rad
  // Across an IMU gap heading and speed follow loose random walks: a car turns at up to ~0.5
  // rad/s and changes speed by ~2 m/s in a few seconds.
  double gap_heading_walk_rad_rts = 0.3;  // rad/sqrt(s)
  double gap_speed_walk_m_s_rts = 1.0;    // m/s/sqrt(s)
};

// Robust losses, in sigmas of the whitened residual (problem_builder.cc).
struct SmootherRobustOptions {
  double lateral_huber_sigmas = 3.0;  // Huber: slip and kerbs
  double mag_cauchy_sigmas = 2.0;     // Cauchy: local fields far beyond the slow error
  double gps_huber_sigmas = 2.0;      // Huber: multipath jumps, held fixes
};

// Model switches (prepared_drive.cc, problem_builder.cc).
struct SmootherModelOptions {
  bool use_imu_attitude = true;  // VN-100 roll/pitch: Euler yaw rate, gravity in a_x and a_y
  // The gyro's pitch held to the IMU's over this time constant, s, for gravity in a_x and for
  // levelling the magnetometer: the VN-100's own pitch follows the car's acceleration of the
  // last 15-30 s, which would push s_a 2-3.5% high and pull tau and x_a (BENCHMARKS.md, "The
  // VN-100's pitch under acceleration"); 0: the IMU's own.
  double gyro_pitch_tau_s = 30.0;
  // ...held to the IMU's pitch cleared of its response to the car's acceleration: accel x less
  // the pitch's gravity, low-passed over this time, s (as the AHRS's filter runs), times a gain
  // fitted on the drive (the IMU's pitch less the gyro's, both high-passed over highpass_s
  // against the gyro's drift; 1.9-2.1 deg per m/s^2 on the recordings, 1.9 for the simulator's
  // 2). What leaks slower than gyro_pitch_tau_s otherwise stays in s_a. 0: not cleared.
  double pitch_response_time_s = 16.0;
  double pitch_response_highpass_s = 60.0;  // s
  double pitch_response_min_r2 = 0.1;       // a weaker fit (little acceleration) is not used
  // ...from samples at least this frequent, Hz, else the IMU's own pitch: a sparsely sampled gyro
  // integrates its vibration into the pitch (on the recordings decimated to 10 Hz, s_a 0.986-
  // 1.023 and outages up to 1.6 times the 40 Hz figure; at 1 Hz s_a 0.82-1.13).
  double gyro_pitch_min_rate_hz = 20.0;
  // The magnetometer levelled, and the Euler yaw rate taken, with the IMU's roll/pitch shifted
  // to the gyro's (EstimateTiltCorrection); gravity is removed with the IMU's own.
  bool level_from_gyro = true;
  // ...the shift fitted beside the IMU pitch's response to its forward acceleration low-passed
  // over this time, s: the VN-100's pitch follows the acceleration of the last 15-30 s, and
  // taken as constant its error in turns (after braking) would shift b_a by -0.02 m/s^2 on the
  // simulated town drives. 0: a constant error.
  double tilt_pitch_accel_time_s = 16.0;
  bool estimate_time_offset = true;         // GPS-IMU time offset tau, else held at 0
  bool estimate_vertical_iron = true;       // b_z, S_xz, S_yz, S_zz under priors; else held
  bool estimate_vertical_coupling = false;  // S_xz, S_yz too (no drive tells them from b_xy)
  // The GPS antenna's distance x_a ahead of the rear axle, under a weak prior; false: held
  // at 0 (the antenna over the axle).
  bool estimate_antenna_arm = true;
  // accel x's centripetal arm tied to x_c (the rigid planar car); false: its own arm, under
  // the x_c prior (accel x sees turns through slip and pitch too).
  bool accel_x_arm_is_x_c = false;
  // The mount's yaw m, the IMU's x axis left of the car's forward, under a weak prior: a mount a
  // few degrees off turns every turn's lateral acceleration into accel x (0.1 of it at 6 deg;
  // freecode23's mount is yawed 7 deg, BENCHMARKS.md "The mount's yaw"). false: held at 0.
  bool estimate_mount_yaw = true;
  // The receiver's own velocity (Doppler, free of the position's wander) where the drive has
  // it, above gps_velocity_min_speed_m_s (m/s; below, receivers hold the course).
  bool use_gps_velocity = true;
  double gps_velocity_min_speed_m_s = 1.0;
  // The fix-time shift follows the acceleration over this many knot intervals either side of
  // the bracket (GpsVelocityFactor): the time offset then converges quadratically.
  int gps_velocity_span_knots = 1;
};

// Priors on the global blocks, weak and explicit (problem_builder.cc, marginals.cc).
struct SmootherPriorOptions {
  double x_c_prior_m = 1.0;              // dashboard mount: about 1 m ahead of the rear axle, m
  double x_c_prior_sigma_m = 2.0;        // m
  double antenna_x_prior_m = 1.0;        // a puck on the dashboard or roof, m
  double antenna_x_prior_sigma_m = 2.0;  // m
  // An accelerometer's scale is within a few % of 1 (the recordings' VN-100s read g at rest
  // 0.4-3.6% off). Weak against a drive's own sigma (0.005-0.015); an outage re-solve, a third
  // of its fixes removed, leans on it.
  double velocity_scale_prior_sigma = 0.03;
  double time_offset_prior_sigma_s = 1.0;      // a puck's latency is well under a second, s
  double lateral_bias_prior_sigma_m_s2 = 0.5;  // mounting roll and accel y offset, m/s^2
  double mount_yaw_prior_sigma_deg = 10.0;     // a dashboard mount's yaw off the car's axis, deg
  double inclination_sigma_deg = 5.0;          // dipole-model dip error, for the b_z prior, deg
  double vertical_soft_iron_prior_rel = 0.05;  // sigma of S_xz, S_yz, S_zz / horizontal scale
  // A calibration prior's hard iron (calibration.json) with at least this sigma, G: a
  // calibration carries over to a drive only partly.
  double calibration_prior_min_sigma_gauss = 0.01;
  // The IMU pitch's bias, deg: b_a against the IMU's own pitch carries it (times g) in its
  // reported sigma, as no drive separates the two.
  double attitude_bias_sigma_deg = 0.3;
};

// Adapt the noise levels after the first solve, and re-solve (noise_adaptation.cc).
struct SmootherAdaptOptions {
  // The lateral density set to what the residuals show (robust scale of block means over
  // lateral_adapt_block_s s), clamped to [min, max] x the option's, and solved again.
  bool adapt_lateral_noise = true;
  double lateral_adapt_min = 0.25;
  double lateral_adapt_max = 1.0;       // never weaker than the density tuned on real drives
  double lateral_adapt_block_s = 10.0;  // s
  // Changes under this fraction are left alone: the measured level itself moves by tens of
  // percent with the block length (the errors are not white).
  double lateral_adapt_deadband = 0.3;
  int lateral_adapt_min_blocks = 30;  // fewer blocks: the level is not measured
  // The knots' a_y error over the samples' white noise (yaw_accel_ratio_from_samples), from at
  // least this many knots; above lateral_ratio_resolve it asks for another solve.
  int lateral_ratio_min_knots = 100;
  double lateral_ratio_resolve = 1.1;
  // The accel bias walk raised by (R / ratio)^2, at most max times, where the accel residuals'
  // means over block_s s show R x the white density above ratio: a slow error the walk must
  // carry (bias drift, the pitch's slowest error), measured with the gyro's pitch in a_x so that
  // the AHRS's response to acceleration is not part of it.
  bool adapt_accel_bias_walk = true;
  double accel_walk_adapt_block_s = 10.0;  // s
  double accel_walk_adapt_ratio = 0.5;
  double accel_walk_adapt_max = 8.0;
  int accel_walk_adapt_min_blocks = 10;  // fewer blocks: the walk is left as it is
  // The magnetometer's per-second sigma (noise.mag_sigma_1s_rad) set from the field residual of
  // the first solve (FieldResidualStats): a field fixed to places with spread s (the across-field
  // sill over B_h, rad) and correlation length l (m) averages over one second at speed v to
  // sqrt(2 s^2 l / v), v the drive's moving speeds as the factor weights them
  // (MagnetometerKnotVariance), plus the nugget's white part, plus a street's own part (variance
  // s_st^2, what pairs across a turn add) held over the runs between turns, sqrt(s_st^2 L / v)
  // with L = E[L_run^2] / E[L_run]. Where the residual's spread less the nugget and the street
  // part is larger than the sill, it takes the sill's place: that part is correlated beyond the
  // lags, so counting it at l is a lower bound. Where the semivariogram reaches no
  // sill the option's sigma stays. Clamped to [min, max] x the option's: min, as the sill
  // measured at one solve is itself uncertain and the slower drifts beyond the lags are not in
  // it; max, as the option is the level tuned on the recordings. Changes under deadband
  // (fraction) are left alone.
  bool adapt_mag_noise = true;
  double mag_adapt_min = 0.33;
  double mag_adapt_max = 1.5;
  double mag_adapt_deadband = 0.15;
  // Transient fields (trucks, bridges, rails) out of the magnetometer factor: spans above
  // reject_sigmas x the field residual's robust scale (at least min_gauss, G), grown while
  // above extend_sigmas and widened by pad_s, s; checked before the first solve and after it.
  bool reject_mag_transients = true;
  double mag_transient_reject_sigmas = 4.0;
  double mag_transient_extend_sigmas = 2.0;
  double mag_transient_pad_s = 0.5;
  // A longer span is a place or the calibration, not a transient, s; and nothing goes when
  // more than max_fraction of the knots would.
  double mag_transient_max_s = 20.0;
  double mag_transient_min_gauss = 0.005;
  double mag_transient_max_fraction = 0.1;
  int mag_transient_min_knots = 100;  // fewer knots with the magnetometer: no check
  // The GPS brackets follow the time offset at every re-solve, and force one where it moved
  // further than this from them, s (the receiver velocity's shift is first order).
  double time_offset_rebracket_s = 0.05;
};

// Solve (solve.cc): Levenberg-Marquardt.
struct SmootherSolverOptions {
  int max_iterations = 60;
  // Ceres' evaluation threads. 1: a job solves the outage re-solve on the machine's second core
  // beside the smoother, and two threads each were slower on two cores.
  int num_threads = 1;
  double function_tolerance = 1e-9;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  // Converged once a step lowers the cost by less than this (absolute): every parameter is
  // then within about 0.045 sigma of the optimum, however long the drive.
  double cost_tolerance = 1e-3;
  // The first solve, whose residuals set the noise levels, stops at a cost change below this,
  // or below adapt_relative_tolerance x the cost where that is larger: the levels are ratios of
  // residual sums, which the remaining decrease moves by a fraction of that size (under 0.3%),
  // and the next solve converges to cost_tolerance. Relative on long drives, whose cost grows
  // with their length while the levels' precision does not need to.
  double adapt_cost_tolerance = 1.0;
  double adapt_relative_tolerance = 1e-3;
  // The cost test only counts while the trust region is at least this large: a step held back
  // by damping gains little for that reason, not because the optimum is near.
  double cost_test_min_radius = 1e4;
  // Levenberg-Marquardt's first trust region (Ceres' default 1e4): less damping of the first
  // steps along the poorly determined directions (time offset, antenna arm, wander).
  double initial_trust_region_radius = 1e8;
  int max_solves = 5;  // the solve and its re-solves, at most
  // Ceres' own Solve instead of navfuse's Levenberg-Marquardt (lm_solver.h: the same steps and
  // tests, the factorisation's analysis kept between iterations and solves): the reference the
  // smoother's solver is checked against; it rebuilds its program and analysis every solve.
  bool ceres_minimizer = false;
  // Ceres' checks as the problem is built: a block that aliases another or is given twice to
  // one factor is a fatal error. Off, as the builder never does either (problem_builder.cc);
  // on, for the tests that hold it to that.
  bool check_problem = false;
};

// Marginals (marginals.cc).
struct SmootherMarginalOptions {
  bool compute_covariance = true;        // marginal 1-sigma of the global parameters
  bool compute_trajectory_sigma = true;  // per-knot 1-sigma (selected inversion)
  // J^T J counts as rank deficient (no sigma, a note) with an LDL^T pivot at or below this
  // times the largest: double precision's reach, as a QR's rank test would have it.
  double min_pivot_ratio = 1e-14;
  // accel x's own arm further than this many sigma from x_c gets a note.
  double arm_note_sigmas = 3.0;
  // The mount's yaw further than this many sigma from 0 gets a note (the user may want to turn
  // the IMU, or to know why accel x alone does not give the car's speed).
  double mount_yaw_note_sigmas = 3.0;
  // Stops at least this long tell how far the IMU's pitch settles while the car stands, which
  // the accel bias's sigma carries (PitchDriftAtStops), s: a shorter one is mostly the braking.
  double pitch_drift_min_stop_s = 8.0;
};

// Blocks held constant at another solve's values (held_blocks.cc), for the outage evaluation's
// all-else-known bound (bench/smoother_real --oracle-globals, --oracle-biases): how far the
// re-solve without the windows' fixes stays from them when nothing but the trajectory is left
// to the data. Not a user option (summary.json does not print it).
struct SmootherHold {
  // The solve whose values are held (its SmootherResult::state, on the same drive and knot
  // grids); null: nothing is held.
  std::shared_ptr<const smoother::State> values;
  bool globals = false;  // every global block (problem_builder.h GlobalBlocks)
  // With globals false, only the global blocks of these names (GlobalBlock::name): which
  // global's estimate an outage figure loses most to.
  std::vector<std::string> global_names;
  // The gyro and accel bias knots, and the GPS wander knots outside gps_excluded_s.
  bool biases = false;
  // Per knot, that solve's stops (SmootherKnot::stationary) in place of the ones found
  // (stops.cc); empty: found.
  std::vector<char> stationary;
  // This solve's values into SmootherResult::state, for another solve to hold (values above);
  // false: state stays null (a copy of every block, for nothing).
  bool keep_values = false;
};

struct SmootherOptions {
  SmootherPrepareOptions prepare;
  SmootherKnotOptions knots;
  SmootherStopOptions stops;
  SmootherInitialOptions init;
  SmootherNoiseOptions noise;
  SmootherRobustOptions robust;
  SmootherModelOptions model;
  SmootherPriorOptions priors;
  SmootherAdaptOptions adapt;
  SmootherSolverOptions solver;
  SmootherMarginalOptions marginals;
  SmootherImuRateOptions imu_rate;  // knots and windows follow a sparse IMU (imu_rate_options.h)
  GpsAltitudeOptions gps_altitude;  // fixes at altitudes no road allows (gps_altitude.h)
  // GPS fixes whose receive time falls in these [start, end] spans (Unix s) are left out
  // (the outage evaluation).
  std::vector<std::pair<double, double>> gps_excluded_s;
  SmootherHold hold;  // blocks held at another solve's values (the outage bound); none as given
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
  // accel x's centripetal arm (model.accel_x_arm_is_x_c false; else x_c), m
  double accel_x_arm_m = kNaN, accel_x_arm_sigma_m = kNaN;
  double mount_yaw_deg = 0, mount_yaw_sigma_deg = kNaN;  // the IMU's x left of forward (0 held)
  double lateral_noise_m_s2_rts = kNaN;    // the lateral density used (after adaptation)
  double accel_bias_walk_m_s2_rts = kNaN;  // the accel bias walk used (after adaptation)
  double mag_sigma_1s_rad = kNaN;          // the magnetometer's 1 s sigma used (after adaptation)
  Calibration initial;                     // the initial values (classical pipeline)
  // Solver report.
  int iterations = 0;
  double wall_s = 0, solve_s = 0, covariance_s = 0;
  StepTimes steps;  // prepare, increments, stops, initial, build, solve, ... in the order run
  std::string termination;
  bool converged = false;
  double initial_cost = 0, final_cost = 0;
  int num_parameters = 0, num_residuals = 0;
  size_t gps_used = 0, gps_excluded = 0, stationary_knots = 0;
  size_t gps_velocity_used = 0;  // fixes whose receiver velocity entered (GpsVelocityFactor)
  // Per Drive::gps fix, whether its altitude is one no road allows (gps_altitude.h).
  std::vector<bool> gps_altitude_suspect;
  std::string sigma_method;  // how the 1-sigma were obtained
  std::vector<std::string> notes;
  // Every parameter block's value at the solution, for holding them in another solve
  // (SmootherHold::values); null unless SmootherHold::keep_values.
  std::shared_ptr<const smoother::State> state;
};

// What the smoother does before it needs initial values: its options followed to the IMU's rate,
// the drive prepared, the IMU integrated between knots, the stops found. A job runs it beside
// the baseline whose series are the initial values.
// Move-only: RunSmoother changes the prepared drive as it solves (transients, noise levels).
struct SmootherInput {
  SmootherInput();
  ~SmootherInput();
  SmootherInput(SmootherInput&&) noexcept;
  SmootherInput& operator=(SmootherInput&&) noexcept;

  Status status;            // the preparation's: RunSmoother returns it where not ok
  SmootherOptions options;  // as followed to the IMU's rate (FollowImuRate)
  std::unique_ptr<smoother::Prepared> prepared;
  std::vector<std::string> notes;
  StepTimes steps;     // prepare, knot_increments, stops
  double seconds = 0;  // their wall time
};
// like: another input of the same drive whose options differ at most in the fixes left out and
// the marginals (the smoother's, for the outage re-solve's): its knot increments are taken where
// its IMU samples and knots are this one's.
SmootherInput PrepareSmootherInput(const Drive& drive, const SmootherOptions& options,
                                   const SmootherInput* like = nullptr);

// Solves the prepared drive. prior and initial may be null (no initial values: the smoother's
// own). progress may be empty.
Status RunSmoother(SmootherInput input, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result);
// The same from the drive: PrepareSmootherInput, then RunSmoother.
Status RunSmoother(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result);

// Which pitch takes gravity out of accel x and levels the magnetometer on this drive.
enum class PitchSource {
  kNone,      // the IMU reports no attitude, or it is not used: gravity stays in accel x
  kImu,       // the IMU's own (gyro_pitch_tau_s 0, or samples below gyro_pitch_min_rate_hz)
  kGyroHeld,  // the gyro's, held to the IMU's over gyro_pitch_tau_s
};
PitchSource SmootherPitchSource(const Drive& drive, const SmootherOptions& o);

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
  // Every window later by this, s: the same drive's figure at other phases of the period, which
  // tells a change of the estimator from the luck of where a few windows fall.
  double offset_s = 0.0;
};

struct OutageWindow {
  double start_s = 0, end_s = 0;  // Unix s
  size_t fixes = 0;               // removed fixes compared
  size_t dr_fixes = 0;            // of those, the ones the dead reckoning covers
  double distance_m = 0;          // GPS path length through the window
  // percent_of_distance: 100 max / distance_m, NaN below 1 m of travel.
  double rms_m = kNaN, max_m = kNaN, percent_of_distance = kNaN;           // smoother
  double dr_rms_m = kNaN, dr_max_m = kNaN, dr_percent_of_distance = kNaN;  // dead reckoning
  // Against the removed fixes the altitude check trusts (gps_altitude.h): how the smoother and
  // the dead reckoning fare where the fixes are worth comparing with.
  size_t trusted_fixes = 0, dr_trusted_fixes = 0;
  double trusted_rms_m = kNaN, dr_trusted_rms_m = kNaN;
};

// Over all windows: RMS over every removed fix, the largest error, and percent_of_distance =
// 100 (sum of the windows' max errors) / (sum of their distances), so that a window with little
// travel weighs by its distance, not as one window in a mean. dr_*: over the windows the dead
// reckoning covers.
struct OutageResult {
  std::vector<OutageWindow> windows;
  double rms_m = kNaN, max_m = kNaN, percent_of_distance = kNaN;
  // rms_m's standard error from the windows' spread: sd of their rms / sqrt(windows), m (NaN
  // with fewer than two windows). Tells a change of rms_m from the luck of where the windows fall.
  double rms_sigma_m = kNaN;
  double dr_rms_m = kNaN, dr_max_m = kNaN, dr_percent_of_distance = kNaN;
  size_t trusted_fixes = 0;  // of every window's removed fixes, the ones trusted
  double trusted_rms_m = kNaN, dr_trusted_rms_m = kNaN;
  std::string dead_reckoning_method;
  SmootherResult solution;  // the re-solve without the removed fixes
};

// Windows [t0 + i P - L, t0 + i P] for i = 1, 2, ... (t0 the first fix plus offset_s) that end
// margin_s before the last fix.
std::vector<std::pair<double, double>> OutageWindows(const Drive& drive,
                                                     const OutageOptions& options);

// The totals of OutageResult from its windows (rms_m, max_m, percent_of_distance, dr_*).
void SumOutageWindows(OutageResult* result);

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
// The re-solve's options from the smoother's: the fixes in OutageWindows left out, no marginals;
// an error where the drive is too short for one window.
Status OutageSolveOptions(const Drive& drive, const SmootherOptions& options,
                          const OutageOptions& outage, SmootherOptions* o);
// EvaluateOutages on an input prepared (PrepareSmootherInput) with OutageSolveOptions' options.
Status EvaluateOutages(const Drive& drive, SmootherInput input, const SmootherPrior* prior,
                       const SmootherInitialValues* initial,
                       const DeadReckoningTrack& dead_reckoning,
                       const SmootherProgressCallback& progress, OutageResult* result);

}  // namespace navfuse
