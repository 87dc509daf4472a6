#include "estimator/outputs/summary.h"

#include <cmath>
#include <fstream>

namespace navfuse {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json SummaryToJson(const Summary& s) {
  nlohmann::json j;
  j["command"] = s.command;
  j["inputs"] = s.inputs;
  j["calibration"] = CalibrationToJson(s.calibration, s.has_sigma ? &s.sigma : nullptr);
  j["metrics"] = s.metrics;
  j["solver"] = s.solver;
  j["options"] = s.options;
  j["notes"] = s.notes;
  j["flags"] = s.flags;
  if (!s.calibration_verdict.is_null()) j["calibration_verdict"] = s.calibration_verdict;
  return j;
}

Status WriteJsonFile(const nlohmann::json& j, const std::string& path) {
  std::ofstream f(path);
  if (!f) return Status::Error(path + ": cannot write");
  // nlohmann writes NaN and infinities as null.
  f << j.dump(2) << "\n";
  f.close();
  if (!f) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Status WriteSummaryJson(const Summary& s, const std::string& path) {
  return WriteJsonFile(SummaryToJson(s), path);
}

nlohmann::json StepTimesToJson(const StepTimes& steps) {
  nlohmann::json j = nlohmann::json::array();
  for (const StepTime& s : steps.steps()) j.push_back({{"step", s.step}, {"seconds", s.seconds}});
  return j;
}

nlohmann::json HeadingErrorToJson(const HeadingError& e) {
  return {{"count", e.count},
          {"rms_deg", JsonNumber(e.rms_deg)},
          {"offset_deg", JsonNumber(e.offset_deg)},
          {"max_abs_deg", JsonNumber(e.max_abs_deg)}};
}

nlohmann::json DeadReckoningErrorToJson(const DeadReckoningError& e) {
  return {{"start_s", JsonNumber(e.start_s)},
          {"error_at_60_s_m", JsonNumber(e.at_60_s_m)},
          {"error_at_120_s_m", JsonNumber(e.at_120_s_m)},
          {"error_at_end_m", JsonNumber(e.at_end_m)},
          {"rms_first_60_s_m", JsonNumber(e.rms_first_60_s_m)},
          {"distance_m", JsonNumber(e.distance_m)},
          {"end_percent_of_distance", JsonNumber(e.end_percent_of_distance)}};
}

nlohmann::json LateralCheckToJson(const LateralCheck& l) {
  return {{"count", l.count},
          {"correlation", JsonNumber(l.correlation)},
          {"gain", JsonNumber(l.gain)},
          {"x_c_least_squares_m", JsonNumber(l.x_c_m)},
          {"x_c_least_squares_sigma_m", JsonNumber(l.x_c_sigma_m)},
          {"x_c_ratio_mean_m", JsonNumber(l.x_c_ratio_mean_m)},
          {"x_c_ratio_count", l.ratio_count}};
}

nlohmann::json SmootherOptionsToJson(const SmootherOptions& o) {
  return {{"knot_interval_s", o.knots.knot_interval_s},
          {"bias_knot_interval_s", o.knots.bias_knot_interval_s},
          {"gyro_noise_rad_rts", o.noise.gyro_noise_rad_rts},
          {"accel_noise_m_s_rts", o.noise.accel_noise_m_s_rts},
          {"lateral_noise_m_s2_rts", o.noise.lateral_noise_m_s2_rts},
          {"lateral_huber_sigmas", o.robust.lateral_huber_sigmas},
          {"adapt_lateral_noise", o.adapt.adapt_lateral_noise},
          {"lateral_adapt_min", o.adapt.lateral_adapt_min},
          {"lateral_adapt_max", o.adapt.lateral_adapt_max},
          {"lateral_adapt_block_s", o.adapt.lateral_adapt_block_s},
          {"lateral_adapt_deadband", o.adapt.lateral_adapt_deadband},
          {"adapt_accel_bias_walk", o.adapt.adapt_accel_bias_walk},
          {"accel_walk_adapt_block_s", o.adapt.accel_walk_adapt_block_s},
          {"accel_walk_adapt_ratio", o.adapt.accel_walk_adapt_ratio},
          {"accel_walk_adapt_max", o.adapt.accel_walk_adapt_max},
          {"yaw_rate_fit_half_window_s", o.knots.yaw_rate_fit_half_window_s},
          {"yaw_accel_errors_in_variables", o.knots.yaw_accel_errors_in_variables},
          {"yaw_rate_noise_window_s", o.knots.yaw_rate_noise_window_s},
          {"yaw_accel_ratio_from_samples", o.knots.yaw_accel_ratio_from_samples},
          {"accel_noise_scales_with_s_a", o.knots.accel_noise_scales_with_s_a},
          {"mag_reference_speed_m_s", o.noise.mag_reference_speed_m_s},
          {"mag_min_speed_m_s", o.noise.mag_min_speed_m_s},
          {"initialise_from_baseline", o.init.initialise_from_baseline},
          {"gap_heading_walk_rad_rts", o.noise.gap_heading_walk_rad_rts},
          {"gap_speed_walk_m_s_rts", o.noise.gap_speed_walk_m_s_rts},
          {"max_sample_hold_s", o.knots.max_sample_hold_s},
          {"kinematics_noise_m_rts", o.noise.kinematics_noise_m_rts},
          {"gyro_bias_walk_rad_s_rts", o.noise.gyro_bias_walk_rad_s_rts},
          {"accel_bias_walk_m_s2_rts", o.noise.accel_bias_walk_m_s2_rts},
          {"mag_sigma_1s_rad", o.noise.mag_sigma_1s_rad},
          {"mag_cauchy_sigmas", o.robust.mag_cauchy_sigmas},
          {"reject_mag_transients", o.adapt.reject_mag_transients},
          {"mag_transient_reject_sigmas", o.adapt.mag_transient_reject_sigmas},
          {"mag_transient_extend_sigmas", o.adapt.mag_transient_extend_sigmas},
          {"mag_transient_pad_s", o.adapt.mag_transient_pad_s},
          {"mag_transient_max_s", o.adapt.mag_transient_max_s},
          {"mag_transient_min_gauss", o.adapt.mag_transient_min_gauss},
          {"mag_transient_max_fraction", o.adapt.mag_transient_max_fraction},
          {"gps_white_sigma_m", o.noise.gps_white_sigma_m},
          {"gps_wander_sigma_m", o.noise.gps_wander_sigma_m},
          {"gps_wander_tau_s", o.noise.gps_wander_tau_s},
          {"gps_wander_knot_interval_s", o.knots.gps_wander_knot_interval_s},
          {"attitude_bias_sigma_deg", o.priors.attitude_bias_sigma_deg},
          {"gps_default_hdop", o.noise.gps_default_hdop},
          {"gps_huber_sigmas", o.robust.gps_huber_sigmas},
          {"use_gps_velocity", o.model.use_gps_velocity},
          {"gps_velocity_sigma_m_s", o.noise.gps_velocity_sigma_m_s},
          {"gps_velocity_min_speed_m_s", o.model.gps_velocity_min_speed_m_s},
          {"gps_velocity_span_knots", o.model.gps_velocity_span_knots},
          {"time_offset_rebracket_s", o.adapt.time_offset_rebracket_s},
          {"estimate_antenna_arm", o.model.estimate_antenna_arm},
          {"antenna_x_prior_m", o.priors.antenna_x_prior_m},
          {"antenna_x_prior_sigma_m", o.priors.antenna_x_prior_sigma_m},
          {"stationary_window_s", o.stops.stationary_window_s},
          {"stationary_gyro_rad_s", o.stops.stationary_gyro_rad_s},
          {"stationary_gyro_std_rad_s", o.stops.stationary_gyro_std_rad_s},
          {"stationary_accel_std_m_s2", o.stops.stationary_accel_std_m_s2},
          {"stationary_gps_speed_m_s", o.stops.stationary_gps_speed_m_s},
          {"min_stationary_s", o.stops.min_stationary_s},
          {"stationary_gap_speed_m_s", o.stops.stationary_gap_speed_m_s},
          {"zero_velocity_sigma_m_s", o.noise.zero_velocity_sigma_m_s},
          {"stationary_heading_sigma_rad", o.noise.stationary_heading_sigma_rad},
          {"use_imu_attitude", o.model.use_imu_attitude},
          {"gyro_pitch_tau_s", o.model.gyro_pitch_tau_s},
          {"level_from_gyro", o.model.level_from_gyro},
          {"estimate_time_offset", o.model.estimate_time_offset},
          {"estimate_vertical_iron", o.model.estimate_vertical_iron},
          {"estimate_vertical_coupling", o.model.estimate_vertical_coupling},
          {"x_c_prior_m", o.priors.x_c_prior_m},
          {"x_c_prior_sigma_m", o.priors.x_c_prior_sigma_m},
          {"accel_x_arm_is_x_c", o.model.accel_x_arm_is_x_c},
          {"velocity_scale_prior_sigma", o.priors.velocity_scale_prior_sigma},
          {"time_offset_prior_sigma_s", o.priors.time_offset_prior_sigma_s},
          {"lateral_bias_prior_sigma_m_s2", o.priors.lateral_bias_prior_sigma_m_s2},
          {"inclination_sigma_deg", o.priors.inclination_sigma_deg},
          {"vertical_soft_iron_prior_rel", o.priors.vertical_soft_iron_prior_rel},
          {"calibration_prior_min_sigma_gauss", o.priors.calibration_prior_min_sigma_gauss},
          {"max_iterations", o.solver.max_iterations},
          {"num_threads", o.solver.num_threads},
          {"function_tolerance", o.solver.function_tolerance},
          {"cost_tolerance", o.solver.cost_tolerance},
          {"adapt_cost_tolerance", o.solver.adapt_cost_tolerance},
          {"initial_trust_region_radius", o.solver.initial_trust_region_radius},
          {"compute_covariance", o.marginals.compute_covariance},
          {"compute_trajectory_sigma", o.marginals.compute_trajectory_sigma},
          {"min_pivot_ratio", o.marginals.min_pivot_ratio},
          {"min_imu_samples", o.prepare.min_imu_samples},
          {"gps_difference_max_span_s", o.prepare.gps_difference_max_span_s},
          {"gps_difference_course_min_speed_m_s", o.prepare.gps_difference_course_min_speed_m_s},
          {"yaw_rate_fit_min_samples", o.knots.yaw_rate_fit_min_samples},
          {"sample_noise_min_differences", o.knots.sample_noise_min_differences},
          {"gap_coverage_fraction", o.knots.gap_coverage_fraction},
          {"full_coverage_fraction", o.knots.full_coverage_fraction},
          {"min_window_samples", o.stops.min_window_samples},
          {"gps_near_s", o.stops.gps_near_s},
          {"slow_threshold_factor", o.stops.slow_threshold_factor},
          {"min_slow_knots", o.stops.min_slow_knots},
          {"idle_vibration_factor", o.stops.idle_vibration_factor},
          {"course_min_speed_m_s", o.init.course_min_speed_m_s},
          {"course_offset_half_window_s", o.init.course_offset_half_window_s},
          {"mag_fit_min_knots", o.init.mag_fit_min_knots},
          {"mag_fit_min_axis_ratio", o.init.mag_fit_min_axis_ratio},
          {"mag_fallback_radius_gauss", o.init.mag_fallback_radius_gauss},
          {"x_c_within_prior_sigmas", o.init.x_c_within_prior_sigmas},
          {"lateral_adapt_min_blocks", o.adapt.lateral_adapt_min_blocks},
          {"lateral_ratio_min_knots", o.adapt.lateral_ratio_min_knots},
          {"lateral_ratio_resolve", o.adapt.lateral_ratio_resolve},
          {"accel_walk_adapt_min_blocks", o.adapt.accel_walk_adapt_min_blocks},
          {"mag_transient_min_knots", o.adapt.mag_transient_min_knots},
          {"gradient_tolerance", o.solver.gradient_tolerance},
          {"parameter_tolerance", o.solver.parameter_tolerance},
          {"cost_test_min_radius", o.solver.cost_test_min_radius},
          {"max_solves", o.solver.max_solves},
          {"arm_note_sigmas", o.marginals.arm_note_sigmas}};
}

nlohmann::json CalibrationOptionsToJson(const CalibrationOptions& o,
                                        const VerdictOptions& verdict) {
  return {{"smoothing_s", o.smoothing_s},
          {"min_turn_rate_rad_s", o.min_turn_rate_rad_s},
          {"max_dropout_s", o.max_dropout_s},
          {"min_turns", o.min_turns},
          {"min_field_gauss", o.min_field_gauss},
          {"max_field_gauss", o.max_field_gauss},
          {"min_axis_ratio", o.min_axis_ratio},
          {"bootstrap_samples", o.bootstrap_samples},
          {"bootstrap_block_s", o.bootstrap_block_s},
          {"bootstrap_threads", o.bootstrap_threads},
          {"seed", o.seed},
          {"inclination_deg", JsonNumber(o.inclination_deg)},
          {"default_inclination_deg", o.default_inclination_deg},
          {"inclination_sigma_deg", o.inclination_sigma_deg},
          {"level_from_gyro", o.level_from_gyro},
          {"verdict", VerdictOptionsToJson(verdict)}};
}

nlohmann::json FilterOptionsToJson(const FilterOptions& o) {
  return {{"sample_rate_hz", o.sample_rate_hz},
          {"crossover_hz", o.crossover_hz},
          {"level_from_gyro", o.level_from_gyro},
          {"heading_offset_deg", JsonNumber(o.heading_offset_deg)},
          {"min_course_speed_m_s", o.min_course_speed_m_s},
          {"stationary_window_s", o.stationary_window_s},
          {"stationary_gyro_rad_s", o.stationary_gyro_rad_s},
          {"stationary_gyro_std_rad_s", o.stationary_gyro_std_rad_s},
          {"stationary_accel_std_m_s2", o.stationary_accel_std_m_s2},
          {"stationary_gps_speed_m_s", o.stationary_gps_speed_m_s},
          {"min_stationary_s", o.min_stationary_s},
          {"min_bias_stop_s", o.min_bias_stop_s},
          {"remove_drift_between_stops", o.remove_drift_between_stops},
          {"clamp_negative_speed", o.clamp_negative_speed},
          {"lateral_smoothing_s", o.lateral_smoothing_s},
          {"x_c_min_yaw_accel_rad_s2", o.x_c_min_yaw_accel_rad_s2},
          {"max_gps_gap_s", o.max_gps_gap_s},
          {"idle_gps_speed_m_s", o.idle_gps_speed_m_s},
          {"dr_start_speed_m_s", o.dr_start_speed_m_s},
          {"lateral_min_speed_m_s", o.lateral_min_speed_m_s}};
}

nlohmann::json MagCalibrationMetricsJson(const MagCalibrationResult& r) {
  const EllipseFit& e = r.ellipse;
  const EllipsoidFit& q = r.ellipsoid;
  nlohmann::json circles = {{"begin_index", r.circles.begin},
                            {"end_index", r.circles.end},
                            {"t_begin_s", JsonNumber(r.circles.t_begin_s)},
                            {"t_end_s", JsonNumber(r.circles.t_end_s)},
                            {"duration_s", JsonNumber(r.circles.t_end_s - r.circles.t_begin_s)},
                            {"gyro_sweep_turns", r.circles.gyro_sweep_rad / (2 * M_PI)},
                            {"mean_rate_deg_s", r.circles.mean_rate_rad_s * 180 / M_PI}};
  nlohmann::json ell = {
      {"frame", "levelled by the circles' mean roll/pitch"},
      {"centre_gauss", {e.centre_gauss.x(), e.centre_gauss.y()}},
      {"semi_major_gauss", e.semi_major_gauss},
      {"semi_minor_gauss", e.semi_minor_gauss},
      {"tilt_deg", e.tilt_rad * 180 / M_PI},
      {"axis_ratio", e.semi_minor_gauss / e.semi_major_gauss},
      {"soft_iron_2x2",
       {{e.soft_iron(0, 0), e.soft_iron(0, 1)}, {e.soft_iron(1, 0), e.soft_iron(1, 1)}}},
      {"field_gauss", e.field_gauss},
      {"residual_rms_gauss", e.residual_rms_gauss},
      {"residual_relative", e.residual_rel},
      {"radius_spread_relative_p5_p95", e.radius_spread_rel},
      {"heading_sweep_turns", e.heading_sweep_turns}};
  nlohmann::json soft = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    soft.push_back({q.soft_iron(i, 0), q.soft_iron(i, 1), q.soft_iron(i, 2)});
  nlohmann::json ellipsoid = {
      {"valid", q.valid},
      {"well_conditioned", q.well_conditioned},
      {"condition", q.condition},
      {"centre_gauss", {q.centre_gauss.x(), q.centre_gauss.y(), q.centre_gauss.z()}},
      {"soft_iron", soft},
      {"field_gauss", q.field_gauss},
      {"residual_rms_gauss", q.residual_rms_gauss},
      {"residual_relative", q.residual_rel}};
  return {{"circles", circles},
          {"ellipse_2d", ell},
          {"ellipsoid_3d", ellipsoid},
          {"mean_roll_deg", r.mean_roll_rad * 180 / M_PI},
          {"mean_pitch_deg", r.mean_pitch_rad * 180 / M_PI},
          {"inclination_deg", r.inclination_deg},
          {"inclination_source", r.inclination_source},
          {"field_horizontal_gauss", e.field_gauss},
          {"scale_gauge", "det of the horizontal 2x2 block of S = 1; field_horizontal_gauss = B_h"},
          {"bootstrap_replicates", r.bootstrap_used}};
}

nlohmann::json BaselineMetricsJson(const BaselineResult& r) {
  nlohmann::json heading = nlohmann::json::object();
  for (const auto& [name, e] : r.heading_errors) heading[name] = HeadingErrorToJson(e);
  nlohmann::json j;
  j["heading_error_deg"] = heading;
  j["heading_error_note"] =
      "against GPS course at fixes faster than min_course_speed_m_s, one constant offset removed "
      "(offset_deg = mean of estimate - course)";
  j["heading_offset_source"] = r.heading_offset_source;
  j["dead_reckoning"] = {{"accel_speed", DeadReckoningErrorToJson(r.dr_accel)},
                         {"gps_speed", DeadReckoningErrorToJson(r.dr_gps_speed)}};
  j["lateral"] = LateralCheckToJson(r.lateral);
  j["velocity"] = {{"accel_speed_rms_vs_gps_m_s", JsonNumber(r.velocity_rms_vs_gps_m_s)}};
  j["stops"] = r.stops;
  j["gps_course_vs_gyro_turn_correlation"] = JsonNumber(r.course_turn_correlation);
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["epochs"] = r.series.t_s.size();
  j["gps_fixes"] = r.gps.t_s.size();
  return j;
}

}  // namespace navfuse
