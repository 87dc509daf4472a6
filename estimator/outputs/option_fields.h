// Every option of the steps a job runs, by the name summary.json "options" prints it under: one
// visitor per options struct, so that writing the options (summary.cc) and setting them by name
// (OptionsFromJson, estimator/common/option_json.h: the Python module's keyword arguments) read
// the same list.
#pragma once

#include "estimator/classical/baseline.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/option_json.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// Calls f(name, field) for every field of o (O: SmootherKnotOptions, const or not).
template <class O, class F>
void VisitKnotOptions(O& o, F&& f) {
  f("knot_interval_s", o.knot_interval_s);
  f("bias_knot_interval_s", o.bias_knot_interval_s);
  f("yaw_rate_fit_half_window_s", o.yaw_rate_fit_half_window_s);
  f("yaw_accel_errors_in_variables", o.yaw_accel_errors_in_variables);
  f("yaw_rate_noise_window_s", o.yaw_rate_noise_window_s);
  f("yaw_accel_ratio_from_samples", o.yaw_accel_ratio_from_samples);
  f("accel_noise_scales_with_s_a", o.accel_noise_scales_with_s_a);
  f("max_sample_hold_s", o.max_sample_hold_s);
  f("gps_wander_knot_interval_s", o.gps_wander_knot_interval_s);
  f("yaw_rate_fit_min_samples", o.yaw_rate_fit_min_samples);
  f("sample_noise_min_differences", o.sample_noise_min_differences);
  f("gap_coverage_fraction", o.gap_coverage_fraction);
  f("full_coverage_fraction", o.full_coverage_fraction);
  f("sample_noise_floors_sigma", o.sample_noise_floors_sigma);
}

// Calls f(name, field) for every field of o (O: SmootherNoiseOptions, const or not).
template <class O, class F>
void VisitNoiseOptions(O& o, F&& f) {
  f("gyro_noise_rad_rts", o.gyro_noise_rad_rts);
  f("accel_noise_m_s_rts", o.accel_noise_m_s_rts);
  f("lateral_noise_m_s2_rts", o.lateral_noise_m_s2_rts);
  f("mag_reference_speed_m_s", o.mag_reference_speed_m_s);
  f("mag_min_speed_m_s", o.mag_min_speed_m_s);
  f("gap_heading_walk_rad_rts", o.gap_heading_walk_rad_rts);
  f("gap_speed_walk_m_s_rts", o.gap_speed_walk_m_s_rts);
  f("kinematics_noise_m_rts", o.kinematics_noise_m_rts);
  f("gyro_bias_walk_rad_s_rts", o.gyro_bias_walk_rad_s_rts);
  f("accel_bias_walk_m_s2_rts", o.accel_bias_walk_m_s2_rts);
  f("mag_sigma_1s_rad", o.mag_sigma_1s_rad);
  f("gps_white_sigma_m", o.gps_white_sigma_m);
  f("gps_wander_sigma_m", o.gps_wander_sigma_m);
  f("gps_wander_tau_s", o.gps_wander_tau_s);
  f("gps_default_hdop", o.gps_default_hdop);
  f("gps_velocity_sigma_m_s", o.gps_velocity_sigma_m_s);
  f("zero_velocity_sigma_m_s", o.zero_velocity_sigma_m_s);
  f("stationary_heading_sigma_rad", o.stationary_heading_sigma_rad);
}

// Calls f(name, field) for every field of o (O: SmootherRobustOptions, const or not).
template <class O, class F>
void VisitRobustOptions(O& o, F&& f) {
  f("lateral_huber_sigmas", o.lateral_huber_sigmas);
  f("mag_cauchy_sigmas", o.mag_cauchy_sigmas);
  f("gps_huber_sigmas", o.gps_huber_sigmas);
}

// Calls f(name, field) for every field of o (O: SmootherAdaptOptions, const or not).
template <class O, class F>
void VisitAdaptOptions(O& o, F&& f) {
  f("adapt_lateral_noise", o.adapt_lateral_noise);
  f("lateral_adapt_min", o.lateral_adapt_min);
  f("lateral_adapt_max", o.lateral_adapt_max);
  f("lateral_adapt_block_s", o.lateral_adapt_block_s);
  f("lateral_adapt_deadband", o.lateral_adapt_deadband);
  f("adapt_accel_bias_walk", o.adapt_accel_bias_walk);
  f("accel_walk_adapt_block_s", o.accel_walk_adapt_block_s);
  f("accel_walk_adapt_ratio", o.accel_walk_adapt_ratio);
  f("accel_walk_adapt_max", o.accel_walk_adapt_max);
  f("adapt_mag_noise", o.adapt_mag_noise);
  f("mag_adapt_min", o.mag_adapt_min);
  f("mag_adapt_max", o.mag_adapt_max);
  f("mag_adapt_deadband", o.mag_adapt_deadband);
  f("reject_mag_transients", o.reject_mag_transients);
  f("mag_transient_reject_sigmas", o.mag_transient_reject_sigmas);
  f("mag_transient_extend_sigmas", o.mag_transient_extend_sigmas);
  f("mag_transient_pad_s", o.mag_transient_pad_s);
  f("mag_transient_max_s", o.mag_transient_max_s);
  f("mag_transient_min_gauss", o.mag_transient_min_gauss);
  f("mag_transient_max_fraction", o.mag_transient_max_fraction);
  f("time_offset_rebracket_s", o.time_offset_rebracket_s);
  f("lateral_adapt_min_blocks", o.lateral_adapt_min_blocks);
  f("lateral_ratio_min_knots", o.lateral_ratio_min_knots);
  f("lateral_ratio_resolve", o.lateral_ratio_resolve);
  f("accel_walk_adapt_min_blocks", o.accel_walk_adapt_min_blocks);
  f("mag_transient_min_knots", o.mag_transient_min_knots);
}

// Calls f(name, field) for every field of o (O: SmootherInitialOptions, const or not).
template <class O, class F>
void VisitInitialOptions(O& o, F&& f) {
  f("initialise_from_baseline", o.initialise_from_baseline);
  f("course_min_speed_m_s", o.course_min_speed_m_s);
  f("course_offset_half_window_s", o.course_offset_half_window_s);
  f("mag_fit_min_knots", o.mag_fit_min_knots);
  f("mag_fit_min_axis_ratio", o.mag_fit_min_axis_ratio);
  f("mag_fallback_radius_gauss", o.mag_fallback_radius_gauss);
  f("x_c_within_prior_sigmas", o.x_c_within_prior_sigmas);
}

// Calls f(name, field) for every field of o (O: SmootherPriorOptions, const or not).
template <class O, class F>
void VisitPriorOptions(O& o, F&& f) {
  f("attitude_bias_sigma_deg", o.attitude_bias_sigma_deg);
  f("antenna_x_prior_m", o.antenna_x_prior_m);
  f("antenna_x_prior_sigma_m", o.antenna_x_prior_sigma_m);
  f("x_c_prior_m", o.x_c_prior_m);
  f("x_c_prior_sigma_m", o.x_c_prior_sigma_m);
  f("mount_yaw_prior_sigma_deg", o.mount_yaw_prior_sigma_deg);
  f("velocity_scale_prior_sigma", o.velocity_scale_prior_sigma);
  f("time_offset_prior_sigma_s", o.time_offset_prior_sigma_s);
  f("lateral_bias_prior_sigma_m_s2", o.lateral_bias_prior_sigma_m_s2);
  f("inclination_sigma_deg", o.inclination_sigma_deg);
  f("vertical_soft_iron_prior_rel", o.vertical_soft_iron_prior_rel);
  f("calibration_prior_min_sigma_gauss", o.calibration_prior_min_sigma_gauss);
}

// Calls f(name, field) for every field of o (O: SmootherModelOptions, const or not).
template <class O, class F>
void VisitModelOptions(O& o, F&& f) {
  f("use_gps_velocity", o.use_gps_velocity);
  f("gps_velocity_min_speed_m_s", o.gps_velocity_min_speed_m_s);
  f("gps_velocity_span_knots", o.gps_velocity_span_knots);
  f("estimate_antenna_arm", o.estimate_antenna_arm);
  f("use_imu_attitude", o.use_imu_attitude);
  f("gyro_pitch_tau_s", o.gyro_pitch_tau_s);
  f("pitch_response_time_s", o.pitch_response_time_s);
  f("pitch_response_highpass_s", o.pitch_response_highpass_s);
  f("pitch_response_min_r2", o.pitch_response_min_r2);
  f("gyro_pitch_min_rate_hz", o.gyro_pitch_min_rate_hz);
  f("level_from_gyro", o.level_from_gyro);
  f("tilt_pitch_accel_time_s", o.tilt_pitch_accel_time_s);
  f("estimate_time_offset", o.estimate_time_offset);
  f("estimate_vertical_iron", o.estimate_vertical_iron);
  f("estimate_vertical_coupling", o.estimate_vertical_coupling);
  f("accel_x_arm_is_x_c", o.accel_x_arm_is_x_c);
  f("estimate_mount_yaw", o.estimate_mount_yaw);
}

// Calls f(name, field) for every field of o (O: SmootherStopOptions, const or not).
template <class O, class F>
void VisitStopOptions(O& o, F&& f) {
  f("stationary_window_s", o.stationary_window_s);
  f("stationary_gyro_rad_s", o.stationary_gyro_rad_s);
  f("stationary_gyro_std_rad_s", o.stationary_gyro_std_rad_s);
  f("stationary_accel_std_m_s2", o.stationary_accel_std_m_s2);
  f("stationary_gps_speed_m_s", o.stationary_gps_speed_m_s);
  f("min_stationary_s", o.min_stationary_s);
  f("stationary_gap_speed_m_s", o.stationary_gap_speed_m_s);
  f("min_window_samples", o.min_window_samples);
  f("gps_near_s", o.gps_near_s);
  f("slow_threshold_factor", o.slow_threshold_factor);
  f("min_slow_knots", o.min_slow_knots);
  f("idle_vibration_factor", o.idle_vibration_factor);
  f("rotation_factor", o.rotation_factor);
  f("rotation_window_s", o.rotation_window_s);
  f("rotation_min_samples_per_knot", o.rotation_min_samples_per_knot);
}

// Calls f(name, field) for every field of o (O: SmootherSolverOptions, const or not).
template <class O, class F>
void VisitSolverOptions(O& o, F&& f) {
  f("max_iterations", o.max_iterations);
  f("num_threads", o.num_threads);
  f("function_tolerance", o.function_tolerance);
  f("cost_tolerance", o.cost_tolerance);
  f("adapt_cost_tolerance", o.adapt_cost_tolerance);
  f("adapt_relative_tolerance", o.adapt_relative_tolerance);
  f("initial_trust_region_radius", o.initial_trust_region_radius);
  f("gradient_tolerance", o.gradient_tolerance);
  f("parameter_tolerance", o.parameter_tolerance);
  f("cost_test_min_radius", o.cost_test_min_radius);
  f("max_solves", o.max_solves);
  f("ceres_minimizer", o.ceres_minimizer);
  f("check_problem", o.check_problem);
}

// Calls f(name, field) for every field of o (O: SmootherMarginalOptions, const or not).
template <class O, class F>
void VisitMarginalOptions(O& o, F&& f) {
  f("compute_covariance", o.compute_covariance);
  f("compute_trajectory_sigma", o.compute_trajectory_sigma);
  f("min_pivot_ratio", o.min_pivot_ratio);
  f("arm_note_sigmas", o.arm_note_sigmas);
  f("mount_yaw_note_sigmas", o.mount_yaw_note_sigmas);
  f("pitch_drift_min_stop_s", o.pitch_drift_min_stop_s);
}

// Calls f(name, field) for every field of o (O: SmootherPrepareOptions, const or not).
template <class O, class F>
void VisitPrepareOptions(O& o, F&& f) {
  f("min_imu_samples", o.min_imu_samples);
  f("gps_difference_max_span_s", o.gps_difference_max_span_s);
  f("gps_difference_course_min_speed_m_s", o.gps_difference_course_min_speed_m_s);
}

// Calls f(name, field) for every field of o (O: SmootherImuRateOptions, const or not).
template <class O, class F>
void VisitImuRateOptions(O& o, F&& f) {
  f("follow_imu_rate", o.follow_imu_rate);
  f("knot_intervals", o.knot_intervals);
  f("hold_intervals", o.hold_intervals);
  f("yaw_rate_fit_intervals", o.yaw_rate_fit_intervals);
  f("noise_window_intervals", o.noise_window_intervals);
}

// Calls f(name, field) for every field of o (O: GpsAltitudeOptions, const or not).
template <class O, class F>
void VisitGpsAltitudeOptions(O& o, F&& f) {
  f("gps_altitude_check", o.check);
  f("gps_altitude_max_grade", o.max_grade);
  f("gps_altitude_margin_m", o.margin_m);
  f("gps_altitude_drift_m_s", o.drift_m_s);
  f("gps_altitude_horizon_s", o.horizon_s);
  f("gps_altitude_suspect_sigma_m", o.suspect_sigma_m);
}

// Calls f(name, field) for every field of o (O: SmootherOptions, const or not): one visitor per
// step's struct above.
template <class O, class F>
void VisitSmootherOptions(O& o, F&& f) {
  VisitKnotOptions(o.knots, f);
  VisitNoiseOptions(o.noise, f);
  VisitRobustOptions(o.robust, f);
  VisitAdaptOptions(o.adapt, f);
  VisitInitialOptions(o.init, f);
  VisitPriorOptions(o.priors, f);
  VisitModelOptions(o.model, f);
  VisitStopOptions(o.stops, f);
  VisitSolverOptions(o.solver, f);
  VisitMarginalOptions(o.marginals, f);
  VisitPrepareOptions(o.prepare, f);
  VisitImuRateOptions(o.imu_rate, f);
  VisitGpsAltitudeOptions(o.gps_altitude, f);
}

// Calls f(name, field) for every field of o (O: CalibrationOptions, const or not).
template <class O, class F>
void VisitCalibrationOptions(O& o, F&& f) {
  f("smoothing_s", o.smoothing_s);
  f("min_turn_rate_rad_s", o.min_turn_rate_rad_s);
  f("max_dropout_s", o.max_dropout_s);
  f("max_sample_step_s", o.max_sample_step_s);
  f("min_imu_samples", o.min_imu_samples);
  f("min_mag_readings", o.min_mag_readings);
  f("min_turns", o.min_turns);
  f("min_field_gauss", o.min_field_gauss);
  f("max_field_gauss", o.max_field_gauss);
  f("min_axis_ratio", o.min_axis_ratio);
  f("bootstrap_samples", o.bootstrap_samples);
  f("bootstrap_block_s", o.bootstrap_block_s);
  f("bootstrap_threads", o.bootstrap_threads);
  f("seed", o.seed);
  f("inclination_deg", o.inclination_deg);
  f("default_inclination_deg", o.default_inclination_deg);
  f("inclination_sigma_deg", o.inclination_sigma_deg);
  f("level_from_gyro", o.level_from_gyro);
}

// Calls f(name, field) for every field of o (O: VerdictOptions, const or not): summary.json
// options.calibration.verdict (calibrate: options.verdict).
template <class O, class F>
void VisitVerdictOptions(O& o, F&& f) {
  f("good_turns", o.good_turns);
  f("marginal_turns", o.marginal_turns);
  f("good_residual_rel", o.good_residual_rel);
  f("marginal_residual_rel", o.marginal_residual_rel);
  f("good_radius_spread_rel", o.good_radius_spread_rel);
  f("marginal_radius_spread_rel", o.marginal_radius_spread_rel);
  f("good_field_factor", o.good_field_factor);
  f("marginal_field_factor", o.marginal_field_factor);
  f("min_field_no_gps_gauss", o.min_field_no_gps_gauss);
  f("max_field_no_gps_gauss", o.max_field_no_gps_gauss);
  f("slope_deg", o.slope_deg);
}

// Calls f(name, field) for every field of o (O: FilterOptions, const or not).
template <class O, class F>
void VisitFilterOptions(O& o, F&& f) {
  f("sample_rate_hz", o.sample_rate_hz);
  f("crossover_hz", o.crossover_hz);
  f("level_from_gyro", o.level_from_gyro);
  f("heading_offset_deg", o.heading_offset_deg);
  f("min_course_speed_m_s", o.min_course_speed_m_s);
  f("stationary_window_s", o.stationary_window_s);
  f("stationary_gyro_rad_s", o.stationary_gyro_rad_s);
  f("stationary_gyro_std_rad_s", o.stationary_gyro_std_rad_s);
  f("stationary_accel_std_m_s2", o.stationary_accel_std_m_s2);
  f("stationary_gps_speed_m_s", o.stationary_gps_speed_m_s);
  f("min_stationary_s", o.min_stationary_s);
  f("min_bias_stop_s", o.min_bias_stop_s);
  f("remove_drift_between_stops", o.remove_drift_between_stops);
  f("clamp_negative_speed", o.clamp_negative_speed);
  f("lateral_smoothing_s", o.lateral_smoothing_s);
  f("x_c_min_yaw_accel_rad_s2", o.x_c_min_yaw_accel_rad_s2);
  f("max_gps_gap_s", o.max_gps_gap_s);
  f("idle_gps_speed_m_s", o.idle_gps_speed_m_s);
  f("dr_start_speed_m_s", o.dr_start_speed_m_s);
  f("lateral_min_speed_m_s", o.lateral_min_speed_m_s);
}

struct SmootherOptionFields {  // VisitSmootherOptions as the visit argument below
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    VisitSmootherOptions(o, f);
  }
};
struct CalibrationOptionFields {  // VisitCalibrationOptions as the visit argument below
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    VisitCalibrationOptions(o, f);
  }
};
struct VerdictOptionFields {  // VisitVerdictOptions as the visit argument below
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    VisitVerdictOptions(o, f);
  }
};
struct FilterOptionFields {  // VisitFilterOptions as the visit argument below
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    VisitFilterOptions(o, f);
  }
};

}  // namespace navfuse
