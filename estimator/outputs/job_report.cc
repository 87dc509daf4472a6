#include "estimator/outputs/job_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "drivers/format.h"
#include "estimator/outputs/comparison.h"
#include "estimator/outputs/report_data.h"
#include "estimator/smoother/field_residual.h"

namespace navfuse {
namespace {

std::string Duration(const Drive& d) {
  if (d.imu.size() < 2) return "no IMU data";
  return Printf("%.0f s", d.imu.back().t_s - d.imu.front().t_s);
}

void AddFigure(ReportSection* sec, const std::vector<ReportFigure>& figs, const char* id,
               const std::string& caption) {
  for (const ReportFigure& f : figs)
    if (f.plot.id == id) {
      ReportFigure g = f;
      if (!caption.empty()) g.caption = caption;
      sec->items.push_back(g);
    }
}

// What the smoother's s_a is on this drive: it scales accel x after gravity is taken out, and
// takes up whatever in that pitch follows the acceleration.
std::string VelocityScaleNote(const Drive& drive, const SmootherOptions& o) {
  const bool attitude = std::any_of(drive.imu.begin(), drive.imu.end(),
                                    [](const ImuSample& s) { return s.has_attitude(); });
  if (!o.model.use_imu_attitude || !attitude)
    return "The velocity scale s_a scales accel x with no pitch taken out: the car's squat and "
           "dive under acceleration tilt accel x and are part of it (3-7% below 1 on four "
           "VN-100 car recordings).";
  if (o.model.gyro_pitch_tau_s > 0)
    return "Gravity was taken out of accel x, and the magnetometer levelled, with the gyro's "
           "pitch held to the IMU's over " +
           Printf("%g", o.model.gyro_pitch_tau_s) +
           " s: the velocity scale s_a is close to the accelerometer's own scale.";
  return "The velocity scale s_a scales accel x after gravity is taken out with the IMU's own "
         "pitch. A VN-100's pitch follows the car's acceleration in part, and s_a takes that up "
         "as well (1.02-1.035 on four VN-100 car recordings), as do the GPS time offset and the "
         "antenna arm (by 0.15-0.2 s and 0.6-0.85 m there); with --gyro-pitch-tau 30 the gyro's "
         "pitch is used and s_a is close to the accelerometer's own scale.";
}

// The recording, the calibration the baseline used, and the comparison table.
ReportSection OverviewSection(const JobResults& r, const nlohmann::json& summary,
                              const nlohmann::json* comparison) {
  const Drive& drive = *r.drive;
  ReportSection overview{"overview", "Overview", {}};
  std::string inputs;
  for (const auto& s : summary["inputs"])
    inputs += (inputs.empty() ? "" : ", ") + s.get<std::string>();
  overview.items.push_back(ReportText{
      "Recording: " + inputs + ". " + std::to_string(drive.imu.size()) + " IMU samples and " +
      std::to_string(drive.gps.size()) + " GPS fixes over " + Duration(drive) + "; " +
      std::to_string(drive.rejects.size()) + " lines rejected by the readers."});
  overview.items.push_back(ReportText{
      "Magnetometer calibration for the baseline: " + r.baseline_calibration.source + "."});
  if (comparison) overview.items.push_back(ComparisonTable(*comparison));
  return overview;
}

// The smoother's, the baseline's or the circles' estimates with 1σ; empty when none.
ReportSection EstimatesSection(const ReportRequest& request, const JobResults& r) {
  ReportSection est{"estimates", "Estimates with 1σ", {}};
  if (r.smoother) {
    est.items.push_back(ReportText{"Smoother: every quantity jointly from the whole drive."});
    ReportTable t = CalibrationTable(r.smoother->calibration, &r.smoother->sigma, nullptr,
                                     "estimates-smoother");
    t.caption = "smoother";
    est.items.push_back(t);
    est.items.push_back(ReportText{VelocityScaleNote(*r.drive, request.smoother_options)});
  }
  if (r.baseline) {
    ReportTable t = CalibrationTable(r.baseline->calibration, &r.baseline->sigma, nullptr,
                                     "estimates-baseline");
    t.caption = "baseline (classical method)";
    est.items.push_back(t);
  }
  const BaselineCalibration& c = r.baseline_calibration;
  if (c.have_circles && !r.baseline) {
    ReportTable t = CalibrationTable(c.calibration, &c.sigma, nullptr, "estimates-circles");
    t.caption = "ellipse fit on the circles";
    est.items.push_back(t);
  }
  return est;
}

// The standard figures, with the velocity axis fitted to the measured speeds and the field
// residual's spread in its caption.
std::vector<ReportFigure> JobFigures(const JobResults& r, const nlohmann::json& flags) {
  const ReportData data = MakeReportData(r, flags);
  std::vector<ReportFigure> figs = BuildStandardFigures(data);
  // The unadjusted accel integral runs away within a minute (the point of the seed's plot): the
  // speed axis follows the measured speeds and lets that line leave the plot.
  double v_max = 0;
  for (const TimeSeries& ts : data.speed_m_s)
    if (ts.name.rfind("IMU, accel x integrated", 0) != 0)
      for (double v : ts.value)
        if (std::isfinite(v)) v_max = std::max(v_max, v);
  for (ReportFigure& f : figs)
    if (f.plot.id == "fig-velocity" && v_max > 0) {
      f.plot.y_max = 1.25 * v_max;
      f.plot.y_min = -0.1 * v_max;
      f.caption +=
          " The unadjusted integral is cut off where it leaves the range of the measured "
          "speeds.";
    }
  if (r.smoother) {
    const FieldResidualStats& fr = r.smoother->field_residual;
    for (ReportFigure& f : figs)
      if (f.plot.id == "fig-field-residual" && std::isfinite(fr.sd_across_gauss))
        f.caption += Printf(
            " Robust spread %.4f G along, %.4f G across; %s.", fr.sd_along_gauss,
            fr.sd_across_gauss,
            std::isfinite(fr.correlation_m)
                ? Printf("along the road it holds for about %.0f m (semivariogram on straights)",
                         fr.correlation_m)
                      .c_str()
                : Printf("no along-road correlation length found within %.0f m of straight road",
                         FieldResidualOptions{}.max_length_m)
                      .c_str());
  }
  return figs;
}

// The figures by section, leaving out the sections without one.
void AddFigureSections(const std::vector<ReportFigure>& figs, Report* rep) {
  ReportSection mag{"magnetometer", "Magnetometer", {}};
  AddFigure(&mag, figs, "fig-mag-xy", "");
  AddFigure(&mag, figs, "fig-mag-time", "");
  AddFigure(&mag, figs, "fig-field-residual", "");
  ReportSection heading{"heading", "Heading", {}};
  AddFigure(&heading, figs, "fig-heading", "");
  ReportSection velocity{"velocity", "Forward velocity", {}};
  AddFigure(&velocity, figs, "fig-velocity", "");
  ReportSection lateral{"lateral", "Lateral acceleration and x_c", {}};
  AddFigure(&lateral, figs, "fig-lateral", "");
  AddFigure(&lateral, figs, "fig-xc", "");
  ReportSection map{"trajectory", "Trajectory", {}};
  AddFigure(&map, figs, "fig-trajectory", "");
  for (ReportSection* s : {&mag, &heading, &velocity, &lateral, &map})
    if (!s->items.empty()) rep->sections.push_back(*s);
}

// summary.json flags as a table, times from the first IMU sample.
ReportSection FlagsSection(const Drive& drive, const nlohmann::json& flags) {
  ReportSection fl{"flags", "Data flags", {}};
  fl.items.push_back(
      ReportText{"What data screening found before the estimators ran, and what was done about "
                 "it. The spans are shaded red on the time plots."});
  ReportTable t;
  t.id = "flags-table";
  t.header = {"kind", "from (s)", "to (s)", "what"};
  const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
  for (const auto& f : flags) {
    auto rel = [&](const char* key) {
      return f.contains(key) && f[key].is_number() ? Printf("%.1f", f[key].get<double>() - t0)
                                                   : std::string();
    };
    t.rows.push_back(
        {f.value("kind", ""), rel("t_begin_s"), rel("t_end_s"), f.value("detail", "")});
  }
  fl.items.push_back(t);
  return fl;
}

}  // namespace

Report BuildJobReport(const ReportRequest& request, const JobResults& r,
                      const nlohmann::json& summary, const nlohmann::json* comparison) {
  Report rep;
  rep.title = "navfuse " + request.command + " — " +
              (request.first_input.empty()
                   ? std::string("drive")
                   : std::filesystem::path(request.first_input).filename().string());
  rep.subtitle = request.command_line.empty() ? request.command : request.command_line;
  rep.sections.push_back(OverviewSection(r, summary, comparison));
  ReportSection est = EstimatesSection(request, r);
  if (!est.items.empty()) rep.sections.push_back(est);
  AddFigureSections(JobFigures(r, summary["flags"]), &rep);

  ReportSection metrics{"metrics", "All metrics", {}};
  metrics.items.push_back(
      JsonColumnsTable("metrics-table", "summary.json metrics, flattened",
                       {{"value", summary.value("metrics", nlohmann::json::object())}}));
  rep.sections.push_back(metrics);
  if (!summary["flags"].empty()) rep.sections.push_back(FlagsSection(*r.drive, summary["flags"]));
  if (!summary["notes"].empty()) {
    ReportSection notes{"notes", "Notes", {}};
    for (const auto& n : summary["notes"]) notes.items.push_back(ReportText{n.get<std::string>()});
    rep.sections.push_back(notes);
  }
  rep.options = summary.value("options", nlohmann::json::object());
  return rep;
}

}  // namespace navfuse
