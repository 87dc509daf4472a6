#include "estimator/outputs/terminal_text.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <utility>
#include <vector>

#include "drivers/format.h"
#include "estimator/outputs/comparison.h"

namespace navfuse {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// "data flags: gps_jump x3, imu_gap x1 (summary.json flags, report)" or nothing.
std::string FlagsLine(const nlohmann::json& flags) {
  if (flags.empty()) return "";
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& f : flags) {
    const std::string kind = f.value("kind", "");
    auto it =
        std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == kind; });
    if (it == counts.end())
      counts.push_back({kind, 1});
    else
      ++it->second;
  }
  std::string line = "data flags:";
  for (size_t i = 0; i < counts.size(); ++i)
    line += (i ? ", " : " ") + counts[i].first + " x" + std::to_string(counts[i].second);
  return line + " (summary.json flags, report)\n";
}

std::string CalibrationLines(const Calibration& c, const Calibration& s) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "hard iron  %.4f %.4f %.4f G  (1-sigma %.4f %.4f %.4f)\n",
                c.hard_iron_gauss.x(), c.hard_iron_gauss.y(), c.hard_iron_gauss.z(),
                s.hard_iron_gauss.x(), s.hard_iron_gauss.y(), s.hard_iron_gauss.z());
  o << buf;
  std::snprintf(buf, sizeof buf,
                "heading offset %.2f deg (%.2f), velocity scale %.4f (%.4f), x_c %.2f m (%.2f), "
                "GPS time offset %.3f s (%.3f)\n",
                c.heading_offset_deg, s.heading_offset_deg, c.velocity_scale, s.velocity_scale,
                c.x_c_m, s.x_c_m, c.gps_time_offset_s, s.gps_time_offset_s);
  o << buf;
  return o.str();
}

// An estimator's summary.json key in words ("vn100_yaw" -> "VN-100 yaw").
std::string EstimatorLabel(const std::string& key) {
  static const std::pair<const char*, const char*> kLabels[] = {
      {"raw_mag", "raw magnetometer"},
      {"calibrated_mag", "calibrated magnetometer"},
      {"vn100_yaw", "VN-100 yaw"},
      {"dead_reckoning", "dead reckoning"}};
  for (const auto& [k, label] : kLabels)
    if (key == k) return label;
  return key;
}

// Against the GPS course, and against that course moved to the rear axle.
std::string HeadingErrorLines(const nlohmann::json& metrics) {
  if (!metrics.contains("heading_error_deg")) return "";
  const nlohmann::json none = nlohmann::json::object();
  const nlohmann::json& axle =
      metrics.contains("heading_error_at_axle_deg") ? metrics["heading_error_at_axle_deg"] : none;
  std::ostringstream t;
  char buf[256];
  t << "heading error against GPS course (RMS deg; at the rear axle):\n";
  for (const auto& [name, e] : metrics["heading_error_deg"].items())
    if (e.contains("rms_deg") && e["rms_deg"].is_number()) {
      const double at =
          axle.contains(name) && axle[name].contains("rms_deg") && axle[name]["rms_deg"].is_number()
              ? axle[name]["rms_deg"].get<double>()
              : kNaN;
      std::snprintf(buf, sizeof buf, "  %-23s %7.2f %7.2f\n", EstimatorLabel(name).c_str(),
                    e["rms_deg"].get<double>(), at);
      t << buf;
    }
  return t.str();
}

}  // namespace

std::string ClosingLines(const nlohmann::json& summary, size_t files, const std::string& dir,
                         const std::string& what, const std::string& report) {
  const nlohmann::json none = nlohmann::json::array();
  const std::string rate = summary.value("imu_rate_low", false)
                               ? "note: " + summary.value("imu_rate_note", std::string()) + "\n"
                               : "";
  return rate + FlagsLine(summary.contains("flags") ? summary["flags"] : none) + "wrote " +
         std::to_string(files) + " files into " + dir + what + "\n" + "report: " + report + "\n";
}

std::string CalibrateText(const MagCalibrationResult& r, const CalibrationVerdict& verdict,
                          double t0_s) {
  const Eigen::Vector3d& b = r.calibration.hard_iron_gauss;
  const Eigen::Vector3d& sb = r.sigma.hard_iron_gauss;
  std::ostringstream t;
  char buf[256];
  std::snprintf(buf, sizeof buf, "circles: %.1f s to %.1f s (%.2f turns)\n",
                r.circles.t_begin_s - t0_s, r.circles.t_end_s - t0_s,
                r.ellipse.heading_sweep_turns);
  t << buf;
  std::snprintf(buf, sizeof buf, "hard iron (G): %.4f %.4f %.4f  (sigma %.4f %.4f %.4f)\n", b.x(),
                b.y(), b.z(), sb.x(), sb.y(), sb.z());
  t << buf;
  std::snprintf(
      buf, sizeof buf, "ellipse: axis ratio %.3f, tilt %.1f deg, field %.4f G, residual %.2f%%\n",
      r.ellipse.semi_minor_gauss / r.ellipse.semi_major_gauss, r.ellipse.tilt_rad * kRadToDeg,
      r.ellipse.field_gauss, 100 * r.ellipse.residual_rel);
  t << buf;
  t << "verdict: " << verdict.summary << "\n";
  for (const VerdictCheck& c : verdict.checks)
    t << "  " << GradeName(c.grade) << std::string(9 - std::string(GradeName(c.grade)).size(), ' ')
      << c.text << "\n";
  return t.str();
}

std::string FilterText(const BaselineResult& r) {
  std::ostringstream t;
  char buf[256];
  t << "heading error against GPS course (RMS deg, offset deg):\n";
  for (const auto& [name, e] : r.heading_errors) {
    std::snprintf(buf, sizeof buf, "  %-23s %7.2f %8.2f  (%zu fixes)\n",
                  EstimatorLabel(name).c_str(), e.rms_deg, e.offset_deg, e.count);
    t << buf;
  }
  std::snprintf(buf, sizeof buf,
                "dead reckoning (accel speed) error: 60 s %.1f m, 120 s %.1f m, end %.1f m "
                "(%.1f%% of %.0f m)\n",
                r.dr_accel.at_60_s_m, r.dr_accel.at_120_s_m, r.dr_accel.at_end_m,
                r.dr_accel.end_percent_of_distance, r.dr_accel.distance_m);
  t << buf;
  std::snprintf(buf, sizeof buf, "x_c %.2f m (sigma %.2f), lateral corr %.2f gain %.2f\n",
                r.lateral.x_c_m, r.lateral.x_c_sigma_m, r.lateral.correlation, r.lateral.gain);
  t << buf;
  return t.str();
}

std::string SolverOutcomeLine(const SmootherResult& r) {
  const char* plural = r.iterations == 1 ? "" : "s";
  if (r.converged)
    return Printf("smoother: converged after %d iteration%s in %.2f s\n", r.iterations, plural,
                  r.wall_s);
  if (r.termination == "NO_CONVERGENCE")
    return Printf(
        "smoother: not converged: stopped at the iteration limit after %d iteration%s in %.2f s "
        "(raise --max-iterations)\n",
        r.iterations, plural, r.wall_s);
  return Printf("smoother: stopped after %d iteration%s in %.2f s, not converged (Ceres: %s)\n",
                r.iterations, plural, r.wall_s, r.termination.c_str());
}

std::string SmootherText(const SmootherResult& r, bool compare, const nlohmann::json& comparison,
                         const nlohmann::json& metrics, const OutageResult* outage,
                         const OutageOptions& outage_options) {
  std::ostringstream t;
  char buf[256];
  t << SolverOutcomeLine(r) << CalibrationLines(r.calibration, r.sigma);
  if (compare) {
    t << "\n" << ComparisonText(comparison) << "\n";
    return t.str();
  }
  t << HeadingErrorLines(metrics);
  if (outage) {
    std::snprintf(buf, sizeof buf,
                  "GPS outages %.0f s every %.0f s (%zu windows): smoother RMS %.1f m max %.1f "
                  "m; dead reckoning RMS %.1f m max %.1f m\n",
                  outage_options.length_s, outage_options.period_s, outage->windows.size(),
                  outage->rms_m, outage->max_m, outage->dr_rms_m, outage->dr_max_m);
    t << buf;
  }
  return t.str();
}

}  // namespace navfuse
