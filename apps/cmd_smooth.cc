// navfuse smooth DRIVE... [--calibration FILE] -o OUTDIR [--outage LEN:PERIOD]: the factor-graph
// smoother, with the baseline beside it and the GPS-outage evaluation built in.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "apps/commands.h"
#include "estimator/baseline.h"
#include "estimator/mag_calibration.h"
#include "estimator/smoother.h"
#include "estimator/summary.h"

namespace navfuse::apps {
namespace {

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json OptionsJson(const SmootherOptions& o) {
  return {{"knot_interval_s", o.knot_interval_s},
          {"bias_knot_interval_s", o.bias_knot_interval_s},
          {"gyro_noise_rad_rts", o.gyro_noise_rad_rts},
          {"accel_noise_m_s_rts", o.accel_noise_m_s_rts},
          {"lateral_noise_m_s2_rts", o.lateral_noise_m_s2_rts},
          {"lateral_huber_sigmas", o.lateral_huber_sigmas},
          {"kinematics_noise_m_rts", o.kinematics_noise_m_rts},
          {"gyro_bias_walk_rad_s_rts", o.gyro_bias_walk_rad_s_rts},
          {"accel_bias_walk_m_s2_rts", o.accel_bias_walk_m_s2_rts},
          {"mag_sigma_1s_rad", o.mag_sigma_1s_rad},
          {"mag_cauchy_sigmas", o.mag_cauchy_sigmas},
          {"gps_white_sigma_m", o.gps_white_sigma_m},
          {"gps_wander_sigma_m", o.gps_wander_sigma_m},
          {"gps_wander_tau_s", o.gps_wander_tau_s},
          {"gps_wander_knot_interval_s", o.gps_wander_knot_interval_s},
          {"attitude_bias_sigma_deg", o.attitude_bias_sigma_deg},
          {"gps_default_hdop", o.gps_default_hdop},
          {"gps_huber_sigmas", o.gps_huber_sigmas},
          {"stationary_window_s", o.stationary_window_s},
          {"stationary_gyro_rad_s", o.stationary_gyro_rad_s},
          {"stationary_gyro_std_rad_s", o.stationary_gyro_std_rad_s},
          {"stationary_accel_std_m_s2", o.stationary_accel_std_m_s2},
          {"stationary_gps_speed_m_s", o.stationary_gps_speed_m_s},
          {"min_stationary_s", o.min_stationary_s},
          {"zero_velocity_sigma_m_s", o.zero_velocity_sigma_m_s},
          {"stationary_heading_sigma_rad", o.stationary_heading_sigma_rad},
          {"use_imu_attitude", o.use_imu_attitude},
          {"estimate_time_offset", o.estimate_time_offset},
          {"estimate_vertical_iron", o.estimate_vertical_iron},
          {"x_c_prior_m", o.x_c_prior_m},
          {"x_c_prior_sigma_m", o.x_c_prior_sigma_m},
          {"velocity_scale_prior_sigma", o.velocity_scale_prior_sigma},
          {"time_offset_prior_sigma_s", o.time_offset_prior_sigma_s},
          {"lateral_bias_prior_sigma_m_s2", o.lateral_bias_prior_sigma_m_s2},
          {"inclination_sigma_deg", o.inclination_sigma_deg},
          {"vertical_soft_iron_prior_rel", o.vertical_soft_iron_prior_rel},
          {"calibration_prior_min_sigma_gauss", o.calibration_prior_min_sigma_gauss},
          {"max_iterations", o.max_iterations},
          {"function_tolerance", o.function_tolerance}};
}

bool ParseOutage(const std::string& text, OutageOptions* o, bool* enabled) {
  if (text == "off" || text == "0" || text == "none") {
    *enabled = false;
    return true;
  }
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    o->length_s = std::stod(text.substr(0, colon));
    o->period_s = std::stod(text.substr(colon + 1));
  } catch (...) {
    return false;
  }
  *enabled = true;
  return o->length_s > 0 && o->period_s > o->length_s;
}

void PrintProgress(const SmootherProgress& p) {
  static const bool tty = isatty(fileno(stderr));
  std::fprintf(stderr, "%ssmooth: %-28s iteration %3d  cost %.6g  %.1f s%s", tty ? "\r" : "",
               p.stage.c_str(), p.iteration, p.cost, p.elapsed_s, tty ? "   " : "\n");
  std::fflush(stderr);
}

}  // namespace

void AddSmoothCommand(CLI::App& app) {
  struct Args {
    InputFlags input;
    std::string out_dir;
    std::string calibration_path;
    std::string outage = "60:180";
    SmootherOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "smooth",
      "the factor-graph smoother: calibration, heading, speed, x_c, biases and the "
      "trajectory jointly, with 1-sigma; GPS-outage evaluation against the baseline");
  AddInputOptions(sub, &args->input);
  sub->add_option("-o,--output", args->out_dir, "output folder")->required();
  sub->add_option("--calibration", args->calibration_path,
                  "calibration.json (or summary.json) from navfuse calibrate: a weak prior on the "
                  "hard iron and the baseline's calibration");
  sub->add_option("--outage", args->outage,
                  "GPS-outage evaluation LEN:PERIOD (s): re-solve with GPS removed LEN s every "
                  "PERIOD s; 'off' to skip")
      ->capture_default_str();
  SmootherOptions& o = args->options;
  sub->add_option("--knot-interval", o.knot_interval_s, "trajectory knot interval (s)")
      ->capture_default_str();
  sub->add_option("--max-iterations", o.max_iterations, "Levenberg-Marquardt iterations")
      ->capture_default_str();
  sub->callback([args]() {
    OutageOptions outage;
    bool outage_on = true;
    if (!ParseOutage(args->outage, &outage, &outage_on))
      throw CommandError{"--outage: expected LEN:PERIOD in seconds with LEN < PERIOD, or off", 2};
    Drive drive = ReadInputs(args->input);
    std::string flip_note;
    if (GpsLongitudeLooksFlipped(drive)) {
      // Everything downstream (baseline, outage comparison, lat/lon out) uses the corrected sign.
      for (GpsFix& f : drive.gps) f.lon_deg = -f.lon_deg;
      flip_note = "GPS longitudes negated: the track mirrored the gyro's turns";
    }
    const std::string what = args->input.paths.empty() ? "" : args->input.paths.front() + ": ";

    // Calibration prior (circles run) and the baseline's calibration.
    std::unique_ptr<SmootherPrior> prior;
    Calibration mag_cal;
    std::string cal_source = "none";
    if (!args->calibration_path.empty()) {
      std::ifstream f(args->calibration_path);
      if (!f) throw CommandError{args->calibration_path + ": cannot read", 1};
      nlohmann::json j;
      try {
        f >> j;
      } catch (const nlohmann::json::exception& e) {
        throw CommandError{args->calibration_path + ": not JSON: " + e.what(), 1};
      }
      prior = std::make_unique<SmootherPrior>();
      prior->sigma.hard_iron_gauss.setZero();
      std::string err = CalibrationFromJson(j, &prior->calibration, &prior->sigma);
      if (!err.empty()) throw CommandError{args->calibration_path + ": " + err, 1};
      mag_cal = prior->calibration;
      cal_source = args->calibration_path;
    } else {
      MagCalibrationResult mr;
      if (CalibrateMagnetometer(drive, CalibrationOptions(), &mr).ok()) {
        mag_cal = mr.calibration;
        cal_source = "circles found in the drive itself (baseline only)";
      }
    }
    BaselineResult baseline;
    const bool have_baseline = RunBaseline(drive, mag_cal, FilterOptions(), &baseline).ok();

    SmootherResult r;
    Status st = RunSmoother(drive, args->options, prior.get(), PrintProgress, &r);
    std::fprintf(stderr, "\n");
    if (!st.ok()) throw CommandError{what + st.message(), 1};

    OutageResult out;
    bool have_outage = false;
    if (outage_on) {
      DeadReckoningTrack dr;
      if (have_baseline) {
        dr.t_s = baseline.series.t_s;
        dr.east_m = baseline.series.dr_east_m;
        dr.north_m = baseline.series.dr_north_m;
      }
      st = EvaluateOutages(drive, args->options, prior.get(), outage, dr, PrintProgress, &out);
      std::fprintf(stderr, "\n");
      if (st.ok()) {
        have_outage = true;
      } else {
        r.notes.push_back("outage evaluation skipped: " + st.message());
      }
    }

    std::error_code ec;
    std::filesystem::create_directories(args->out_dir, ec);
    if (ec) throw CommandError{args->out_dir + ": cannot create: " + ec.message(), 1};
    st = WriteTrajectoryCsv(SmootherTrajectory(r), args->out_dir + "/trajectory.csv");
    if (!st.ok()) throw CommandError{st.message(), 1};
    if (have_outage) {
      std::filesystem::create_directories(args->out_dir + "/outage", ec);
      st = WriteTrajectoryCsv(SmootherTrajectory(out.solution),
                              args->out_dir + "/outage/trajectory.csv");
      if (!st.ok()) throw CommandError{st.message(), 1};
    }

    Summary s;
    s.command = "smooth";
    s.inputs = drive.sources.empty() ? args->input.paths : drive.sources;
    s.calibration = r.calibration;
    s.has_sigma = true;
    s.sigma = r.sigma;
    nlohmann::json metrics =
        have_baseline ? BaselineMetricsJson(baseline) : nlohmann::json::object();
    if (have_baseline && baseline.has_gps) {
      std::vector<double> t, h;
      for (const SmootherKnot& k : r.knots) {
        t.push_back(k.t_s);
        h.push_back(k.heading_rad);
      }
      const HeadingError he =
          HeadingErrorAgainstCourse(t, h, baseline.gps, FilterOptions().min_course_speed_m_s);
      metrics["heading_error_deg"]["smoother"] = HeadingErrorToJson(he);
    }
    nlohmann::json rts = {{"smoother_m", Num(ReturnToStartError(r))}};
    if (have_baseline && !baseline.series.dr_east_m.empty()) {
      const auto& e = baseline.series.dr_east_m;
      const auto& n = baseline.series.dr_north_m;
      rts["baseline_dead_reckoning_m"] =
          Num(std::hypot(e.back() - e.front(), n.back() - n.front()));
    }
    if (have_outage && !out.solution.knots.empty())
      rts["smoother_with_outages_m"] = Num(ReturnToStartError(out.solution));
    metrics["return_to_start"] = rts;
    if (have_outage) {
      nlohmann::json windows = nlohmann::json::array(), per = nlohmann::json::array();
      for (const OutageWindow& w : out.windows) {
        windows.push_back({w.start_s, w.end_s});
        per.push_back({{"start_s", w.start_s},
                       {"end_s", w.end_s},
                       {"fixes", w.fixes},
                       {"distance_m", w.distance_m},
                       {"smoother",
                        {{"rms_m", Num(w.rms_m)},
                         {"max_m", Num(w.max_m)},
                         {"percent_of_distance", Num(w.percent_of_distance)}}},
                       {"dead_reckoning",
                        {{"rms_m", Num(w.dr_rms_m)},
                         {"max_m", Num(w.dr_max_m)},
                         {"percent_of_distance", Num(w.dr_percent_of_distance)}}}});
      }
      metrics["gps_outage"] = {{"length_s", outage.length_s},
                               {"period_s", outage.period_s},
                               {"windows_s", windows},
                               {"smoother",
                                {{"rms_m", Num(out.rms_m)},
                                 {"max_m", Num(out.max_m)},
                                 {"mean_percent_of_distance", Num(out.mean_percent)}}},
                               {"dead_reckoning",
                                {{"rms_m", Num(out.dr_rms_m)},
                                 {"max_m", Num(out.dr_max_m)},
                                 {"mean_percent_of_distance", Num(out.dr_mean_percent)},
                                 {"method", out.dead_reckoning_method}}},
                               {"per_window", per},
                               {"solver",
                                {{"iterations", out.solution.iterations},
                                 {"wall_seconds", out.solution.wall_s},
                                 {"termination", out.solution.termination}}}};
    }
    metrics["lateral_bias_m_s2"] = {{"value", r.lateral_bias_m_s2},
                                    {"sigma", Num(r.lateral_bias_sigma_m_s2)}};
    metrics["horizontal_field_gauss"] = Num(r.horizontal_field_gauss);
    metrics["stationary_knots"] = r.stationary_knots;
    s.metrics = metrics;
    s.solver = {{"method", "Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY (SuiteSparse CHOLMOD)"},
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
                {"sigma_method", r.sigma_method},
                {"scale_gauge",
                 "B_h = 1 inside the solve; soft_iron reported with its horizontal 2x2 block "
                 "normalised to determinant 1, B_h in metrics.horizontal_field_gauss"},
                {"vertical_iron",
                 args->options.estimate_vertical_iron
                     ? "b_z, S_xz, S_yz, S_zz estimated under priors (b_z from the dipole dip, "
                       "cross terms 0): weakly observable from driving, sigma near the prior's"
                     : "b_z, S_xz, S_yz, S_zz held at their initial values"},
                {"calibration_prior", cal_source}};
    s.options = OptionsJson(args->options);
    if (have_outage) s.options["outage"] = args->outage;
    s.notes = r.notes;
    if (!flip_note.empty()) s.notes.insert(s.notes.begin(), flip_note);
    st = WriteSummaryJson(s, args->out_dir + "/summary.json");
    if (!st.ok()) throw CommandError{st.message(), 1};

    const Calibration& c = r.calibration;
    const Calibration& g = r.sigma;
    std::printf("%s after %d iterations, %.2f s\n", r.termination.c_str(), r.iterations, r.wall_s);
    std::printf("hard iron  %.4f %.4f %.4f G  (1-sigma %.4f %.4f %.4f)\n", c.hard_iron_gauss.x(),
                c.hard_iron_gauss.y(), c.hard_iron_gauss.z(), g.hard_iron_gauss.x(),
                g.hard_iron_gauss.y(), g.hard_iron_gauss.z());
    std::printf(
        "heading offset %.2f deg (%.2f), velocity scale %.4f (%.4f), x_c %.2f m (%.2f), "
        "GPS time offset %.3f s (%.3f)\n",
        c.heading_offset_deg, g.heading_offset_deg, c.velocity_scale, g.velocity_scale, c.x_c_m,
        g.x_c_m, c.gps_time_offset_s, g.gps_time_offset_s);
    if (metrics.contains("heading_error_deg")) {
      std::printf("heading error against GPS course (RMS deg):\n");
      for (const auto& [name, e] : metrics["heading_error_deg"].items())
        if (e.contains("rms_deg") && e["rms_deg"].is_number())
          std::printf("  %-15s %7.2f\n", name.c_str(), e["rms_deg"].get<double>());
    }
    if (have_outage)
      std::printf(
          "GPS outages %.0f s every %.0f s (%zu windows): smoother RMS %.1f m max %.1f m; "
          "dead reckoning RMS %.1f m max %.1f m\n",
          outage.length_s, outage.period_s, out.windows.size(), out.rms_m, out.max_m, out.dr_rms_m,
          out.dr_max_m);
    std::printf("wrote %s/summary.json and trajectory.csv\n", args->out_dir.c_str());
  });
}

}  // namespace navfuse::apps
