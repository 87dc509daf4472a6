#include "estimator/outputs/summary.h"

#include <cmath>
#include <fstream>

#include "estimator/outputs/option_fields.h"

namespace navfuse {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

double NumberAt(const nlohmann::json& object, const std::string& key) {
  if (!object.is_object()) return kNaN;
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : kNaN;
}

nlohmann::json SummaryToJson(const Summary& s) {
  nlohmann::json j;
  j["command"] = s.command;
  j["inputs"] = s.inputs;
  j["imu_rate_hz"] = JsonNumber(s.imu_rate_hz);
  j["imu_rate_low"] = s.imu_rate_low;
  if (s.imu_rate_low) j["imu_rate_note"] = s.imu_rate_note;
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
  return OptionsToJson(o, SmootherOptionFields());
}

nlohmann::json CalibrationOptionsToJson(const CalibrationOptions& o,
                                        const VerdictOptions& verdict) {
  nlohmann::json j = OptionsToJson(o, CalibrationOptionFields());
  j["verdict"] = OptionsToJson(verdict, VerdictOptionFields());
  return j;
}

nlohmann::json FilterOptionsToJson(const FilterOptions& o) {
  return OptionsToJson(o, FilterOptionFields());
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
                            {"yaw_sweep_turns", JsonNumber(r.circles.yaw_sweep_rad / (2 * M_PI))},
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
