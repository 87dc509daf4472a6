#include "estimator/outputs/job_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "drivers/format.h"
#include "estimator/common/imu_rate.h"
#include "estimator/outputs/comparison.h"
#include "estimator/outputs/report_data.h"
#include "estimator/outputs/report_flags.h"
#include "estimator/outputs/report_headline.h"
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
  const PitchSource pitch = SmootherPitchSource(drive, o);
  if (pitch == PitchSource::kNone)
    return std::string(o.model.use_imu_attitude ? "This IMU reports no roll or pitch"
                                                : "The IMU's roll and pitch were not used "
                                                  "(--imu-attitude 0)") +
           ", so gravity stays in accel x: on a hill the accel bias walk carries the grade "
           "(0.17 m/s^2 per degree), and the car's squat and dive, which tilt accel x in step "
           "with the acceleration, are taken up by the velocity scale s_a (3-7% below 1 on four "
           "VN-100 car recordings smoothed without their pitch): s_a is not the accelerometer's "
           "scale here.";
  if (pitch == PitchSource::kGyroHeld)
    return "Gravity was taken out of accel x, and the magnetometer levelled, with the gyro's "
           "pitch held to the IMU's over " +
           Printf("%g", o.model.gyro_pitch_tau_s) +
           " s: the velocity scale s_a is close to the accelerometer's own scale.";
  const std::string why =
      o.model.gyro_pitch_tau_s > 0
          ? Printf("its samples at %.3g Hz are too sparse to integrate the gyro's pitch from",
                   MeasureImuRate(drive.imu).hz)
          : std::string("--gyro-pitch-tau 0");
  return "The velocity scale s_a scales accel x after gravity is taken out with the IMU's own "
         "pitch (" +
         why +
         "). A VN-100's pitch follows the car's acceleration in part, and s_a takes that up as "
         "well (1.02-1.035 on four VN-100 car recordings), as do the GPS time offset and the "
         "antenna arm (by 0.15-0.2 s and 0.6-0.85 m there).";
}

// The figures of the given ids side by side, in that order.
ReportFigureRow FigureRow(const std::vector<ReportFigure>& figs,
                          const std::vector<std::string>& ids) {
  ReportFigureRow row;
  for (const std::string& id : ids)
    for (const ReportFigure& f : figs)
      if (f.plot.id == id) row.figures.push_back(f);
  return row;
}

// The answer's evidence: the marked comparison table, heading and heading error side by side,
// the recording, the calibration the baseline used and which calibration the exports hold.
ReportSection OverviewSection(const JobResults& r, const nlohmann::json& summary,
                              const nlohmann::json* comparison,
                              const std::vector<ReportFigure>& figs) {
  const Drive& drive = *r.drive;
  ReportSection overview{"overview", "Overview", {}};
  if (comparison) overview.items.push_back(ComparisonTable(*comparison));
  ReportFigureRow heading = FigureRow(figs, {"fig-heading", "fig-heading-error"});
  if (!heading.figures.empty()) overview.items.push_back(std::move(heading));
  std::string inputs;
  for (const auto& s : summary["inputs"])
    inputs += (inputs.empty() ? "" : ", ") + s.get<std::string>();
  overview.items.push_back(ReportText{
      "Recording: " + inputs + ". " + std::to_string(drive.imu.size()) + " IMU samples and " +
      std::to_string(drive.gps.size()) + " GPS fixes over " + Duration(drive) + "; " +
      std::to_string(drive.rejects.size()) + " lines rejected by the readers."});
  overview.items.push_back(ReportText{
      "Magnetometer calibration for the baseline: " + r.baseline_calibration.source + "."});
  if (summary.contains("exports_note") && summary["exports_note"].is_string())
    overview.items.push_back(ReportText{summary["exports_note"].get<std::string>()});
  return overview;
}

// The truth of a simulated drive: truth.json, TRUTH.json or <name>_truth.json beside the first
// input, when it holds a calibration. False when there is none.
bool TruthBeside(const std::string& input, Calibration* truth, std::string* path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (input.empty() || !fs::is_regular_file(input, ec)) return false;
  const fs::path dir = fs::path(input).parent_path();
  const std::string stem = fs::path(input).stem().string();
  for (const std::string& name :
       {std::string("truth.json"), std::string("TRUTH.json"), stem + "_truth.json"}) {
    const fs::path p = dir / name;
    if (!fs::is_regular_file(p, ec)) continue;
    std::ifstream in(p);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("calibration") || !j.contains("trajectory_csv")) continue;
    if (!CalibrationFromJson(j["calibration"], truth).empty()) continue;
    *path = p.string();
    return true;
  }
  return false;
}

// One table: a row per quantity, a column per estimator (the baseline, the smoother ± 1σ, the
// circles' fit where the baseline did not run, the truth of a simulated drive).
ReportSection EstimatesSection(const ReportRequest& request, const JobResults& r) {
  ReportSection est{"estimates", "Estimates with 1σ", {}};
  std::vector<EstimateColumn> cols;
  const BaselineCalibration& c = r.baseline_calibration;
  const bool have_mag = c.have_circles || c.source.rfind("none", 0) != 0;
  // The baseline's own sigma holds its heading offset, biases and x_c; the magnetometer's is
  // the circles' bootstrap (or the calibration file's).
  Calibration baseline_sigma;
  if (r.baseline) {
    baseline_sigma = r.baseline->sigma;
    baseline_sigma.hard_iron_gauss = c.sigma.hard_iron_gauss;
    baseline_sigma.soft_iron = c.sigma.soft_iron;
    cols.push_back({"baseline (classical) ± 1σ", &r.baseline->calibration, &baseline_sigma,
                    have_mag ? kMagTerms | kMotionTerms : kMotionTerms});
  } else if (c.have_circles) {
    cols.push_back({"ellipse fit on the circles ± 1σ", &c.calibration, &c.sigma, kMagTerms});
  }
  if (r.smoother) cols.push_back({"smoother ± 1σ", &r.smoother->calibration, &r.smoother->sigma});
  if (cols.empty()) return est;
  Calibration truth;
  std::string truth_path;
  const bool have_truth = TruthBeside(request.first_input, &truth, &truth_path);
  if (have_truth) cols.push_back({"truth", &truth, nullptr});
  ReportTable t = EstimatesTable(cols, "estimates-table");
  if (r.baseline)
    t.note = "The baseline's magnetometer calibration: " + c.source +
             "; its heading offset, biases and x_c are its own. \"—\": not estimated by it.";
  else
    t.note = "\"—\": not estimated by this command.";
  if (have_truth) t.note += " Truth from " + truth_path + ".";
  est.items.push_back(std::move(t));
  if (r.smoother)
    est.items.push_back(ReportText{VelocityScaleNote(*r.drive, request.smoother_options)});
  return est;
}

// The standard figures, with the velocity axis fitted to the measured speeds and the field
// residual's spread in its caption.
std::vector<ReportFigure> JobFigures(const JobResults& r, const nlohmann::json& summary) {
  const nlohmann::json filter =
      summary.value("options", nlohmann::json::object()).value("filter", nlohmann::json::object());
  const ReportData data =
      MakeReportData(r, summary["flags"],
                     filter.value("min_course_speed_m_s", FilterOptions{}.min_course_speed_m_s));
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
  AddFigure(&heading, figs, "fig-heading-sources", "");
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

}  // namespace

Report BuildJobReport(const ReportRequest& request, const JobResults& r,
                      const nlohmann::json& summary, const nlohmann::json* comparison) {
  Report rep;
  rep.title = "navfuse " + request.command + " — " +
              (request.first_input.empty()
                   ? std::string("drive")
                   : std::filesystem::path(request.first_input).filename().string());
  rep.subtitle = request.command_line.empty() ? request.command : request.command_line;
  rep.headline = ReportHeadline(r, summary, comparison);
  const std::vector<ReportFigure> figs = JobFigures(r, summary);
  rep.sections.push_back(OverviewSection(r, summary, comparison, figs));
  // A calibration is judged by its figures first; a drive by its numbers.
  const bool figures_first = request.command == "calibrate";
  if (figures_first) AddFigureSections(figs, &rep);
  ReportSection est = EstimatesSection(request, r);
  if (!est.items.empty()) rep.sections.push_back(est);
  if (!figures_first) AddFigureSections(figs, &rep);

  ReportSection metrics{"metrics", "All metrics", {}};
  ReportDetails all;
  all.id = "metrics-details";
  all.summary = "Every number of summary.json metrics, flattened (open for the table)";
  nlohmann::json m = summary.value("metrics", nlohmann::json::object());
  m.erase("comparison");  // the table above
  all.tables.push_back(JsonColumnsTable("metrics-table", "", {{"value", m}}));
  metrics.items.push_back(std::move(all));
  rep.sections.push_back(metrics);
  if (!summary["flags"].empty())
    rep.sections.push_back(
        FlagsSection(summary["flags"], r.drive->imu.empty() ? 0.0 : r.drive->imu.front().t_s));
  if (!summary["notes"].empty()) {
    ReportSection notes{"notes", "Notes", {}};
    for (const auto& n : summary["notes"]) notes.items.push_back(ReportText{n.get<std::string>()});
    rep.sections.push_back(notes);
  }
  rep.options = summary.value("options", nlohmann::json::object());
  return rep;
}

}  // namespace navfuse
