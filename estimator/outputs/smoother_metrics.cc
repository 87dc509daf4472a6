#include "estimator/outputs/smoother_metrics.h"

#include <cmath>
#include <vector>

#include "drivers/format.h"
#include "estimator/outputs/summary.h"

namespace navfuse {
namespace {

// heading_error_deg.smoother, and every estimator against the rear axle's course.
void AddHeadingMetrics(const SmootherResult& r, const BaselineResult& baseline, double vmin,
                       nlohmann::json* metrics) {
  std::vector<double> t, h;
  for (const SmootherKnot& k : r.knots) {
    t.push_back(k.t_s);
    h.push_back(k.heading_rad);
  }
  (*metrics)["heading_error_deg"]["smoother"] =
      HeadingErrorToJson(HeadingErrorAgainstCourse(t, h, baseline.gps, vmin));
  // Beside the error, the smoother's own 1-sigma heading, RMS over the knots (null without the
  // trajectory's sigma): an honest sigma keeps the error of the same order.
  double s2 = 0;
  size_t ns = 0;
  for (const SmootherKnot& k : r.knots)
    if (std::isfinite(k.sigma_heading_rad)) s2 += k.sigma_heading_rad * k.sigma_heading_rad, ++ns;
  (*metrics)["heading_error_deg"]["smoother"]["sigma_rms_deg"] =
      JsonNumber(ns ? std::sqrt(s2 / ns) / kDeg : kNaN);
  // The same against the course moved to the rear axle with the smoother's time offset,
  // antenna arm and yaw rate: the column above keeps the antenna's lead in turns in it.
  AxleCourse axle;
  const Calibration& c = r.calibration;
  axle.time_offset_s = std::isfinite(c.gps_time_offset_s) ? c.gps_time_offset_s : 0.0;
  axle.antenna_x_m = std::isfinite(c.gps_antenna_x_m) ? c.gps_antenna_x_m : 0.0;
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    axle.rate_t_s.push_back(0.5 * (t[k] + t[k + 1]));
    axle.rate_rad_s.push_back((h[k + 1] - h[k]) / (t[k + 1] - t[k]));
  }
  const BaselineSeries& b = baseline.series;
  nlohmann::json& at_axle = (*metrics)["heading_error_at_axle_deg"];
  for (const auto& [name, heading] : HeadingEstimates(b))
    at_axle[name] = HeadingErrorToJson(
        HeadingErrorAgainstAxleCourse(b.t_s, *heading, baseline.gps, vmin, axle));
  at_axle["smoother"] =
      HeadingErrorToJson(HeadingErrorAgainstAxleCourse(t, h, baseline.gps, vmin, axle));
  (*metrics)["heading_error_at_axle_note"] = Printf(
      "heading against the GPS course of the rear axle: each fix at t - %.3f s (the time "
      "offset), its course less the lead of the antenna %.2f m ahead in turns, atan(omega "
      "x_a / V), with the smoother's offset, arm and yaw rate; one constant offset removed "
      "per estimator",
      axle.time_offset_s, axle.antenna_x_m);
}

// The smoother's antenna track on GPS's clock (a knot at t is the fix logged at t + tau).
void AntennaTrack(const SmootherResult& r, std::vector<double>* t_s, std::vector<double>* east_m,
                  std::vector<double>* north_m) {
  const double tau =
      std::isfinite(r.calibration.gps_time_offset_s) ? r.calibration.gps_time_offset_s : 0.0;
  for (const SmootherKnot& k : r.knots) {
    const Eigen::Vector2d p = AntennaPositionAt(r, k.t_s);
    t_s->push_back(k.t_s + tau);
    east_m->push_back(p.x());
    north_m->push_back(p.y());
  }
}

double SmootherEndToStart(const SmootherResult& r, const GpsSeries& gps) {
  std::vector<double> t, e, n;
  AntennaTrack(r, &t, &e, &n);
  return EndToStartErrorAgainstGps(t, e, n, gps);
}

// metrics.end_to_start_vs_gps: each track's end-to-start vector against GPS's.
nlohmann::json EndToStartJson(const SmootherResult& r, const BaselineResult& baseline,
                              const OutageResult* out) {
  const GpsSeries& gps = baseline.gps;
  nlohmann::json j = {
      {"gps_end_to_start_m", JsonNumber(GpsEndToStartDistance(gps))},
      {"smoother_m", JsonNumber(SmootherEndToStart(r, gps))},
      {"baseline_dead_reckoning_m",
       JsonNumber(EndToStartErrorAgainstGps(baseline.series.t_s, baseline.series.dr_east_m,
                                            baseline.series.dr_north_m, gps))},
      {"note",
       "|(track end - track start) - (GPS end - GPS start)| between the first and the last GPS "
       "fix the track covers (the smoother's antenna at t - tau); gps_end_to_start_m: how far "
       "GPS's last fix lies from its first"}};
  if (out && !out->solution.knots.empty())
    j["smoother_with_outages_m"] = JsonNumber(SmootherEndToStart(out->solution, gps));
  return j;
}

// metrics.gps_outage: the windows, the smoother's and the dead reckoning's drift in them.
nlohmann::json OutageJson(const OutageResult& out, const OutageOptions& options) {
  nlohmann::json windows = nlohmann::json::array(), per = nlohmann::json::array();
  for (const OutageWindow& w : out.windows) {
    windows.push_back({w.start_s, w.end_s});
    per.push_back({{"start_s", w.start_s},
                   {"end_s", w.end_s},
                   {"fixes", w.fixes},
                   {"dead_reckoning_fixes", w.dr_fixes},
                   {"trusted_fixes", w.trusted_fixes},
                   {"distance_m", w.distance_m},
                   {"smoother",
                    {{"rms_m", JsonNumber(w.rms_m)},
                     {"max_m", JsonNumber(w.max_m)},
                     {"percent_of_distance", JsonNumber(w.percent_of_distance)},
                     {"trusted_rms_m", JsonNumber(w.trusted_rms_m)}}},
                   {"dead_reckoning",
                    {{"rms_m", JsonNumber(w.dr_rms_m)},
                     {"trusted_rms_m", JsonNumber(w.dr_trusted_rms_m)},
                     {"max_m", JsonNumber(w.dr_max_m)},
                     {"percent_of_distance", JsonNumber(w.dr_percent_of_distance)}}}});
  }
  return {{"length_s", options.length_s},
          {"period_s", options.period_s},
          {"windows_s", windows},
          {"smoother",
           {{"rms_m", JsonNumber(out.rms_m)},
            {"rms_sigma_m", JsonNumber(out.rms_sigma_m)},
            {"max_m", JsonNumber(out.max_m)},
            {"percent_of_distance", JsonNumber(out.percent_of_distance)},
            {"trusted_rms_m", JsonNumber(out.trusted_rms_m)}}},
          {"dead_reckoning",
           {{"rms_m", JsonNumber(out.dr_rms_m)},
            {"trusted_rms_m", JsonNumber(out.dr_trusted_rms_m)},
            {"max_m", JsonNumber(out.dr_max_m)},
            {"percent_of_distance", JsonNumber(out.dr_percent_of_distance)},
            {"method", out.dead_reckoning_method}}},
          {"per_window", per},
          {"trusted_fixes", out.trusted_fixes},
          {"trusted_note",
           "trusted_rms_m: the same RMS over the removed fixes the GPS altitude check trusts "
           "(trusted_fixes of them; a fix at an altitude no road allows is off horizontally too)"},
          {"percent_of_distance_note",
           "100 x (sum over the windows of the largest error in each) / (sum of the GPS distance "
           "travelled in them); per_window holds each window's own 100 max / distance (null "
           "below 1 m of travel)"},
          {"solver",
           {{"iterations", out.solution.iterations},
            {"wall_seconds", out.solution.wall_s},
            {"termination", out.solution.termination}}}};
}

nlohmann::json FieldResidualJson(const FieldResidualStats& fr) {
  const FieldResidualOptions o;  // what AnalyseFieldResidual measured with
  return {
      {"knots", fr.samples},
      {"sd_along_gauss", JsonNumber(fr.sd_along_gauss)},
      {"sd_across_gauss", JsonNumber(fr.sd_across_gauss)},
      {"correlation_m", JsonNumber(fr.correlation_m)},
      {"sill_gauss", JsonNumber(std::sqrt(fr.sill_gauss2))},
      {"nugget_gauss", JsonNumber(std::sqrt(fr.nugget_gauss2))},
      {"street_gauss", JsonNumber(std::sqrt(fr.street_gauss2))},
      {"street_variance_standard_errors", JsonNumber(fr.street_gauss2 / fr.street_se_gauss2)},
      {"street_length_m", JsonNumber(fr.street_length_m)},
      {"note",
       Printf("the magnetometer's corrected, levelled field minus the Earth field the smoothed "
              "heading gives, along magnetic north and across it, at the knots whose factor was "
              "used (robust sd, gauss); its along-road correlation from the across component's "
              "semivariogram on straights, fitted as nugget + sill (1 - exp(-d / "
              "correlation_m)); street_gauss: the part that holds along a street and changes at "
              "a turn (pairs %.0f-%.0f m apart turned by %.0f deg or more against pairs on one "
              "heading, within one street or on any, whichever differ less), its variance's "
              "distance from none in standard errors over %d spans of road, and "
              "street_length_m, E[L^2] / E[L] of the runs between turns; per knot in "
              "trajectory.csv",
              o.street_min_lag_m, o.street_max_lag_m, o.turn_deg, o.street_blocks)}};
}

}  // namespace

nlohmann::json SmootherMetrics(const SmootherResult& r, const BaselineResult* baseline,
                               const OutageResult* out, double min_course_speed_m_s,
                               const OutageOptions& outage_options) {
  nlohmann::json metrics = baseline ? BaselineMetricsJson(*baseline) : nlohmann::json::object();
  if (baseline && baseline->has_gps)
    AddHeadingMetrics(r, *baseline, min_course_speed_m_s, &metrics);
  if (baseline && baseline->has_gps)
    metrics["end_to_start_vs_gps"] = EndToStartJson(r, *baseline, out);
  if (out) metrics["gps_outage"] = OutageJson(*out, outage_options);
  metrics["lateral_bias_m_s2"] = {{"value", r.lateral_bias_m_s2},
                                  {"sigma", JsonNumber(r.lateral_bias_sigma_m_s2)}};
  metrics["mount_yaw_deg"] = {{"value", r.mount_yaw_deg},
                              {"sigma", JsonNumber(r.mount_yaw_sigma_deg)}};
  metrics["accel_x_arm_m"] = {{"value", JsonNumber(r.accel_x_arm_m)},
                              {"sigma", JsonNumber(r.accel_x_arm_sigma_m)}};
  metrics["horizontal_field_gauss"] = JsonNumber(r.horizontal_field_gauss);
  metrics["field_residual"] = FieldResidualJson(r.field_residual);
  metrics["stationary_knots"] = r.stationary_knots;
  return metrics;
}

nlohmann::json SmootherSolverJson(const SmootherResult& r, const SmootherOptions& o,
                                  const std::string& cal_source) {
  const char* method =
      o.solver.ceres_minimizer
          ? "Levenberg-Marquardt, Ceres' SPARSE_NORMAL_CHOLESKY (SuiteSparse CHOLMOD)"
          : "Levenberg-Marquardt (Ceres' step control and tests), normal equations "
            "by sparse Cholesky (SuiteSparse CHOLMOD) with the global parameters "
            "as a dense border, its analysis kept between solves";
  return {{"method", method},
          {"iterations", r.iterations},
          {"wall_seconds", r.wall_s},
          {"solve_seconds", r.solve_s},
          {"covariance_seconds", r.covariance_s},
          {"termination", r.termination},
          {"converged", r.converged},
          {"initial_cost", r.initial_cost},
          {"final_cost", r.final_cost},
          {"parameters", r.num_parameters},
          {"residuals", r.num_residuals},
          {"knots", r.knots.size()},
          {"gps_fixes_used", r.gps_used},
          {"gps_velocities_used", r.gps_velocity_used},
          {"sigma_method", r.sigma_method},
          {"lateral_noise_used_m_s2_rts", JsonNumber(r.lateral_noise_m_s2_rts)},
          {"accel_bias_walk_used_m_s2_rts", JsonNumber(r.accel_bias_walk_m_s2_rts)},
          {"mag_sigma_used_1s_rad", JsonNumber(r.mag_sigma_1s_rad)},
          {"scale_gauge",
           "B_h = 1 inside the solve; soft_iron reported with its horizontal 2x2 block "
           "normalised to determinant 1, B_h in metrics.horizontal_field_gauss"},
          {"vertical_iron", o.model.estimate_vertical_iron
                                ? "b_z, S_xz, S_yz, S_zz estimated under priors (b_z from the "
                                  "dipole dip, cross terms 0): weakly observable from driving, "
                                  "sigma near the prior's"
                                : "b_z, S_xz, S_yz, S_zz held at their initial values"},
          {"calibration_prior", cal_source}};
}

}  // namespace navfuse
