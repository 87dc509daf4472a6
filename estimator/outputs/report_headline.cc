#include "estimator/outputs/report_headline.h"

#include <cmath>
#include <map>

#include "drivers/format.h"
#include "drivers/samples.h"
#include "estimator/outputs/summary.h"

namespace navfuse {
namespace {

const nlohmann::json* Row(const nlohmann::json* cmp, const std::string& key) {
  if (!cmp || !cmp->contains("rows")) return nullptr;
  for (const auto& r : (*cmp)["rows"])
    if (r.value("key", "") == key) return &r;
  return nullptr;
}

double Value(const nlohmann::json* row, const std::string& column) {
  return row && row->contains("values") ? NumberAt((*row)["values"], column) : kNaN;
}

std::string Label(const nlohmann::json& cmp, const std::string& column) {
  static const std::map<std::string, std::string> kWords = {
      {"smoother", "the smoother"},          {"filter", "the complementary filter"},
      {"vn100_yaw", "the VN-100's own yaw"}, {"calibrated_mag", "the calibrated magnetometer"},
      {"raw_mag", "the raw magnetometer"},   {"gyro", "the integrated gyro"},
      {"dead_reckoning", "dead reckoning"}};
  const auto it = kWords.find(column);
  if (it != kWords.end()) return it->second;
  for (const auto& c : cmp["columns"])
    if (c.value("key", "") == column) return c.value("label", column);
  return column;
}

std::string CalibrationLine(const JobResults& r, const nlohmann::json& summary) {
  if (summary.contains("calibration_verdict") && summary["calibration_verdict"].is_object()) {
    const auto& v = summary["calibration_verdict"];
    return "Magnetometer calibration on the circles: " +
           v.value("summary", v.value("grade", std::string("no verdict"))) + ".";
  }
  const BaselineCalibration& c = r.baseline_calibration;
  if (c.have_circles) {
    const EllipseFit& e = c.circles.ellipse;
    return Printf(
        "Magnetometer calibration on the circles: %.1f turns, fit residual %.1f%% of the %.3f G "
        "field, radius spread %.0f%%.",
        e.heading_sweep_turns, 100 * e.residual_rel, e.field_gauss, 100 * e.radius_spread_rel);
  }
  if (c.source.rfind("none", 0) != 0) return "Magnetometer calibration: " + c.source + ".";
  return std::string(
             "No magnetometer calibration for the baseline: no circles in this drive and "
             "no --calibration given") +
         (r.smoother ? "; the smoother estimates hard and soft iron from the drive itself." : ".");
}

std::string HeadingLine(const nlohmann::json& cmp) {
  const nlohmann::json* row = Row(&cmp, "heading_rms_deg");
  const std::string best = row && row->contains("best") && (*row)["best"].is_string()
                               ? (*row)["best"].get<std::string>()
                               : "";
  if (best.empty()) return "";
  std::string text =
      "Best heading: " + Label(cmp, best) +
      Printf(", %.2f° RMS against the GPS course with its mean offset removed", Value(row, best));
  std::string others;
  for (const char* col : {"smoother", "filter", "vn100_yaw"}) {
    const double v = Value(row, col);
    if (col == best || !std::isfinite(v)) continue;
    others += (others.empty() ? "" : ", ") + Label(cmp, col) + Printf(" %.2f°", v);
  }
  return text + (others.empty() ? "" : " (" + others + ")") + ".";
}

// " Against only the 308 of 360 removed fixes whose altitude a road allows (...), the smoother's
// RMS is 2.6 m." where the GPS altitude check distrusted some of them; "" otherwise.
std::string TrustedOutageText(const nlohmann::json& outage) {
  size_t fixes = 0;
  for (const auto& w : outage.value("per_window", nlohmann::json::array()))
    fixes += w.value("fixes", size_t{0});
  const size_t trusted = outage.value("trusted_fixes", fixes);
  const double rms = NumberAt(outage.value("smoother", nlohmann::json::object()), "trusted_rms_m");
  if (trusted >= fixes || !std::isfinite(rms)) return "";
  return Printf(
      " Against only the %zu of %zu removed fixes whose altitude a road allows (the others "
      "look like multipath), the smoother's RMS is %.1f m.",
      trusted, fixes, rms);
}

std::string OutageLine(const nlohmann::json& cmp, const nlohmann::json& metrics) {
  const nlohmann::json* rms = Row(&cmp, "outage_rms_m");
  const nlohmann::json* max = Row(&cmp, "outage_max_m");
  const double s = Value(rms, "smoother"), dr = Value(rms, "dead_reckoning");
  if (!std::isfinite(s) && !std::isfinite(dr)) return "";
  const auto& o = metrics.value("gps_outage", nlohmann::json::object());
  std::string text = Printf("Without GPS for %.0f s in every %.0f s, ", o.value("length_s", kNaN),
                            o.value("period_s", kNaN));
  if (std::isfinite(s))
    text +=
        Printf("the smoother stays within %.1f m RMS (%.1f m at worst)", s, Value(max, "smoother"));
  if (std::isfinite(dr))
    text += Printf("%sdead reckoning drifts %.1f m RMS (%.0f m at worst)",
                   std::isfinite(s) ? "; " : "", dr, Value(max, "dead_reckoning"));
  return text + "." + TrustedOutageText(o);
}

std::string RecordingLine(const Drive& d, const nlohmann::json& summary) {
  const double span = d.imu.size() > 1 ? d.imu.back().t_s - d.imu.front().t_s : 0;
  const double rate = span > 0 ? (d.imu.size() - 1) / span : kNaN;
  std::string text = Printf("The recording: %zu IMU samples", d.imu.size());
  if (std::isfinite(rate)) text += Printf(" (%.0f Hz)", rate);
  text += Printf(" and %zu GPS fixes over %.0f s", d.gps.size(), span);
  const size_t flags = summary.contains("flags") ? summary["flags"].size() : 0;
  if (flags > 0) text += Printf("; %zu data flags (see Data flags)", flags);
  return text + ".";
}

}  // namespace

std::vector<std::string> ReportHeadline(const JobResults& r, const nlohmann::json& summary,
                                        const nlohmann::json* comparison) {
  std::vector<std::string> lines;
  lines.push_back(CalibrationLine(r, summary));
  if (comparison) {
    const nlohmann::json metrics = summary.value("metrics", nlohmann::json::object());
    for (const std::string& l : {HeadingLine(*comparison), OutageLine(*comparison, metrics)})
      if (!l.empty()) lines.push_back(l);
  }
  if (r.drive) lines.push_back(RecordingLine(*r.drive, summary));
  return lines;
}

}  // namespace navfuse
