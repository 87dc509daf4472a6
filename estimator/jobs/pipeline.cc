#include "estimator/jobs/pipeline.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/format.h"
#include "estimator/jobs/initial_values.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/report.h"
#include "estimator/outputs/summary.h"
#include "estimator/screening/handedness.h"
#include "estimator/screening/screening.h"

namespace navfuse {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double Wrap360(double deg) {
  if (!std::isfinite(deg)) return deg;
  double w = std::fmod(deg, 360.0);
  return w < 0 ? w + 360.0 : w;
}

Status MakeDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(dir + ": cannot create: " + ec.message());
  return Status::Ok();
}

// Paths written, relative to out_dir.
class FileList {
 public:
  explicit FileList(std::string out_dir) : out_dir_(std::move(out_dir)) {}
  void Add(const std::string& path) {
    std::error_code ec;
    std::string rel = std::filesystem::relative(path, out_dir_, ec).generic_string();
    files_.push_back(ec || rel.empty() ? path : rel);
  }
  void AddAll(const std::vector<std::string>& paths) {
    for (const auto& p : paths) Add(p);
  }
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::string out_dir_;
  std::vector<std::string> files_;
};

// The circles' fit, or the file the user gave, as the baseline's magnetometer calibration.
struct CalibrationChoice {
  Calibration calibration;  // identity when none
  Calibration sigma;
  std::string source = "none (raw magnetometer)";
  bool have_circles = false;
  MagCalibrationResult circles;
};

CalibrationChoice ChooseCalibration(const Drive& drive, const JobRequest& request) {
  CalibrationChoice c;
  c.sigma = Calibration();
  c.sigma.soft_iron.setZero();
  c.sigma.velocity_scale = 0;
  if (request.calibration) {
    c.calibration = request.calibration->calibration;
    c.sigma = request.calibration->sigma;
    c.source = request.calibration->path;
    return c;
  }
  if (CalibrateMagnetometer(drive, request.calibration_options, &c.circles).ok()) {
    c.have_circles = true;
    c.calibration = c.circles.calibration;
    c.sigma = c.circles.sigma;
    c.source = "circles found in the drive itself";
  }
  return c;
}

// The files the recording was read from, else the paths as given.
std::vector<std::string> Inputs(const Drive& drive, const JobRequest& request) {
  return drive.sources.empty() ? request.inputs : drive.sources;
}

CalibrationProvenance CirclesProvenance(const MagCalibrationResult& r, const Drive& drive,
                                        const JobRequest& request) {
  CalibrationProvenance p;
  p.method = "2-D ellipse fit of the levelled field on the circles (lab's form)";
  p.inputs = Inputs(drive, request);
  p.t_begin_s = r.circles.t_begin_s;
  p.t_end_s = r.circles.t_end_s;
  p.samples = static_cast<int>(r.circles.end - r.circles.begin);
  p.field_gauss = r.ellipse.field_gauss;
  p.residual_rms_gauss = r.ellipse.residual_rms_gauss;
  p.heading_sweep_turns = r.ellipse.heading_sweep_turns;
  p.sigma_method = "moving-block bootstrap (" + std::to_string(r.bootstrap_used) + " replicates)";
  p.notes = r.notes;
  return p;
}

CalibrationProvenance SmootherProvenance(const SmootherResult& r, const Drive& drive,
                                         const JobRequest& request) {
  CalibrationProvenance p;
  p.method = "factor-graph smoother over the whole drive (magnetometer jointly with heading)";
  p.inputs = Inputs(drive, request);
  if (!r.knots.empty()) {
    p.t_begin_s = r.knots.front().t_s;
    p.t_end_s = r.knots.back().t_s;
  }
  p.samples = static_cast<int>(drive.imu.size());
  p.field_gauss = r.horizontal_field_gauss;
  p.sigma_method = r.sigma_method;
  p.notes = r.notes;
  return p;
}

// Time-series helpers for the report.
TimeSeries Series(std::string name, const std::vector<double>& t, const std::vector<double>& v,
                  double scale = 1.0, bool wrap = false) {
  TimeSeries s;
  s.name = std::move(name);
  s.t_s = t;
  s.value.reserve(v.size());
  for (double x : v) s.value.push_back(wrap ? Wrap360(x * scale) : x * scale);
  return s;
}

// A horizontal line from t0 to t1.
TimeSeries Constant(std::string name, double t0, double t1, double v) {
  TimeSeries s;
  s.name = std::move(name);
  s.t_s = {t0, t1};
  s.value = {v, v};
  return s;
}

bool AnyFinite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// x_c from a_y - omega V = x_c omega_dot + c by least squares in windows of window_s: how
// steady the lever arm looks along the drive (the seed's plot).
TimeSeries WindowedXc(const BaselineSeries& s, double window_s, double min_yaw_accel) {
  TimeSeries out;
  out.name = "x_c per " + Printf("%.0f", window_s) + " s window (baseline)";
  out.markers = true;
  if (s.t_s.empty()) return out;
  size_t i = 0;
  while (i < s.t_s.size()) {
    const double t_end = s.t_s[i] + window_s;
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    size_t j = i;
    for (; j < s.t_s.size() && s.t_s[j] < t_end; ++j) {
      const double x = s.yaw_accel_rad_s2[j];
      const double y = s.accel_y_smooth_m_s2[j] - s.omega_v_m_s2[j];
      if (!std::isfinite(x) || !std::isfinite(y) || s.stationary[j]) continue;
      n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double var = sxx - sx * sx / std::max(n, 1.0);
    // Enough yaw acceleration in the window for the slope to mean something.
    if (n > 20 && var / n > min_yaw_accel * min_yaw_accel) {
      out.t_s.push_back(0.5 * (s.t_s[i] + s.t_s[j - 1]));
      out.value.push_back((sxy - sx * sy / n) / var);
    }
    i = j;
  }
  return out;
}

// A track in the report's frame from one in another frame.
EnuTrack Reframe(std::string name, const LocalFrame& from, const LocalFrame& to,
                 const std::vector<double>& t, const std::vector<double>& e,
                 const std::vector<double>& n) {
  EnuTrack out;
  out.name = std::move(name);
  const bool same = from.lat0_deg() == to.lat0_deg() && from.lon0_deg() == to.lon0_deg();
  for (size_t k = 0; k < t.size(); ++k) {
    out.t_s.push_back(t[k]);
    if (same || !std::isfinite(e[k]) || !std::isfinite(n[k])) {
      out.east_m.push_back(e[k]);
      out.north_m.push_back(n[k]);
      continue;
    }
    const Eigen::Vector3d ll = from.ToGeodetic(Eigen::Vector3d(e[k], n[k], 0));
    const Eigen::Vector3d enu = to.ToEnu(ll.x(), ll.y(), 0);
    out.east_m.push_back(enu.x());
    out.north_m.push_back(enu.y());
  }
  return out;
}

EnuTrack SmootherEnu(std::string name, const SmootherResult& r) {
  EnuTrack t;
  t.name = std::move(name);
  for (const SmootherKnot& k : r.knots) {
    t.t_s.push_back(k.t_s);
    t.east_m.push_back(k.east_m);
    t.north_m.push_back(k.north_m);
  }
  return t;
}

struct Results {
  const Drive* drive = nullptr;
  CalibrationChoice choice;
  const BaselineResult* baseline = nullptr;
  const SmootherResult* smoother = nullptr;
  const OutageResult* outage = nullptr;
  std::vector<std::pair<double, double>> outage_windows;
  std::vector<DataFlag> flags;
};

ReportData MakeReportData(const Results& r) {
  ReportData d;
  const Drive& drive = *r.drive;
  // Magnetometer in the body frame, raw and corrected by the best calibration at hand.
  const Calibration& cal = r.smoother ? r.smoother->calibration : r.choice.calibration;
  for (const ImuSample& s : drive.imu) {
    if (!s.mag_gauss.allFinite()) continue;
    d.mag_t_s.push_back(s.t_s);
    d.mag_raw_x_gauss.push_back(s.mag_gauss.x());
    d.mag_raw_y_gauss.push_back(s.mag_gauss.y());
    // Levelled by the sample's roll/pitch, as the heading uses it: in the body frame a pitched
    // IMU sees part of the vertical field on x, and the circle would sit off the origin.
    double roll = 0, pitch = 0;
    SampleTilt(s, &roll, &pitch);
    const Eigen::Vector3d c =
        LevelRotation(roll, pitch) * (cal.soft_iron * (s.mag_gauss - cal.hard_iron_gauss));
    d.mag_cal_x_gauss.push_back(c.x());
    d.mag_cal_y_gauss.push_back(c.y());
  }
  if (r.choice.have_circles)
    d.calibration_windows.push_back(
        {r.choice.circles.circles.t_begin_s, r.choice.circles.circles.t_end_s});
  for (const auto& [a, b] : r.outage_windows) d.gps_outages.push_back({a, b});
  // A single bad fix is an instant: drawn 2 s wide so that it shows.
  for (const DataFlag& f : r.flags)
    if (std::isfinite(f.t_begin_s) && std::isfinite(f.t_end_s) && f.kind != "no_circles" &&
        f.kind != "no_gps" && f.kind != "never_moves")  // whole-drive facts, not spans
      d.flagged.push_back(
          {std::min(f.t_begin_s, f.t_end_s - 1.0), std::max(f.t_end_s, f.t_begin_s + 1.0)});

  if (const BaselineResult* b = r.baseline) {
    const BaselineSeries& s = b->series;
    d.heading_deg.push_back(
        Series("magnetometer, raw", s.t_s, s.mag_heading_raw_rad, kRadToDeg, true));
    d.heading_deg.push_back(
        Series("magnetometer, calibrated", s.t_s, s.mag_heading_cal_rad, kRadToDeg, true));
    d.heading_deg.push_back(Series("gyro", s.t_s, s.gyro_heading_rad, kRadToDeg, true));
    d.heading_deg.push_back(
        Series("complementary filter", s.t_s, s.filter_heading_rad, kRadToDeg, true));
    if (AnyFinite(s.vn_yaw_rad)) {
      // The sensor's yaw is against its own idea of north: drawn with the constant offset the
      // metrics remove, so that its shape can be compared.
      const auto it = b->heading_errors.find("vn100_yaw");
      const double off = it != b->heading_errors.end() && std::isfinite(it->second.offset_deg)
                             ? it->second.offset_deg
                             : 0.0;
      TimeSeries vn = Series("VN-100 yaw (" + Printf("%+.1f", -off) + " deg offset applied)", s.t_s,
                             s.vn_yaw_rad, kRadToDeg, true);
      for (double& v : vn.value) v = Wrap360(v - off);
      d.heading_deg.push_back(vn);
    }
    if (b->has_gps) {
      TimeSeries course = Series("GPS course", b->gps.t_s, b->gps.course_rad, kRadToDeg, true);
      course.markers = true;
      d.heading_deg.push_back(course);
      TimeSeries v = Series("GPS speed", b->gps.t_s, b->gps.speed_m_s);
      v.markers = true;
      d.speed_m_s.push_back(v);
    }
    // Accel x integrated as it is, before the adjustments (the seed's first plot).
    std::vector<double> raw(s.t_s.size(), 0.0);
    for (size_t k = 1; k < s.t_s.size(); ++k) {
      const double a = s.accel_x_m_s2[k - 1];
      raw[k] = raw[k - 1] + (std::isfinite(a) ? a : 0.0) * (s.t_s[k] - s.t_s[k - 1]);
    }
    TimeSeries raw_v = Series("IMU, accel x integrated (no adjustment)", s.t_s, raw);
    raw_v.dashed = true;
    d.speed_m_s.push_back(raw_v);
    d.speed_m_s.push_back(
        Series("IMU, adjusted (bias at stops, zero at stops)", s.t_s, s.speed_accel_m_s));
    d.lateral_m_s2.push_back(Series("ω·V (gyro z × GPS speed)", s.t_s, s.omega_v_m_s2));
    d.lateral_m_s2.push_back(Series("measured a_y", s.t_s, s.accel_y_smooth_m_s2));
    TimeSeries w = WindowedXc(s, 60.0, 0.02);
    if (!w.t_s.empty()) d.x_c_m.push_back(w);
    if (std::isfinite(b->lateral.x_c_m) && !s.t_s.empty())
      d.x_c_m.push_back(Constant("least squares over the drive (baseline)", s.t_s.front(),
                                 s.t_s.back(), b->lateral.x_c_m));
    const LocalFrame& to = r.smoother ? r.smoother->frame : b->frame;
    if (b->has_gps) {
      EnuTrack g = Reframe("GPS", b->frame, to, b->gps.t_s, b->gps.east_m, b->gps.north_m);
      g.markers = true;
      d.tracks.push_back(g);
    }
    d.tracks.push_back(
        Reframe("dead reckoning (baseline)", b->frame, to, s.t_s, s.dr_east_m, s.dr_north_m));
  }
  if (const SmootherResult* sm = r.smoother) {
    std::vector<double> t, h, v;
    for (const SmootherKnot& k : sm->knots) {
      t.push_back(k.t_s);
      h.push_back(k.heading_rad);
      v.push_back(k.speed_m_s);
    }
    d.heading_deg.push_back(Series("smoother", t, h, kRadToDeg, true));
    d.speed_m_s.push_back(Series("smoother", t, v));
    if (!t.empty())
      d.x_c_m.push_back(Constant("smoother", t.front(), t.back(), sm->calibration.x_c_m));
    d.tracks.push_back(SmootherEnu("smoother", *sm));
    TimeSeries along{"along magnetic north", t, {}, "#1f77b4"};
    TimeSeries across{"across (east of magnetic north)", t, {}, "#ff7f0e"};
    TimeSeries left_out{"left out (transient field): magnitude", t, {}, "#9467bd"};
    left_out.markers = true;
    bool any_left_out = false;
    for (const SmootherKnot& k : sm->knots) {
      along.value.push_back(k.mag_used ? k.field_along_gauss : kNaN);
      across.value.push_back(k.mag_used ? k.field_across_gauss : kNaN);
      const bool out = !k.mag_used && std::isfinite(k.field_along_gauss);
      left_out.value.push_back(out ? std::hypot(k.field_along_gauss, k.field_across_gauss) : kNaN);
      any_left_out = any_left_out || out;
    }
    d.field_residual_gauss.push_back(std::move(along));
    d.field_residual_gauss.push_back(std::move(across));
    if (any_left_out) d.field_residual_gauss.push_back(std::move(left_out));
    if (r.outage && !r.outage->solution.knots.empty())
      d.tracks.push_back(
          SmootherEnu("smoother, GPS removed in the outage windows", r.outage->solution));
  }
  return d;
}

std::vector<Track> MakeTracks(const Results& r) {
  std::vector<Track> tracks;
  if (const BaselineResult* b = r.baseline) {
    if (b->has_gps) {
      Track g{"GPS", {}};
      for (const GpsFix& f : r.drive->gps)
        g.points.push_back({f.utc_s, f.lat_deg, f.lon_deg, f.alt_m});
      tracks.push_back(g);
      Trajectory dr = BaselineTrajectory(*b);
      tracks.push_back(TrackFromTrajectory("dead reckoning (baseline)", dr));
    }
  }
  if (r.smoother)
    tracks.push_back(TrackFromTrajectory("smoother", SmootherTrajectory(*r.smoother)));
  if (r.outage && !r.outage->solution.knots.empty())
    tracks.push_back(TrackFromTrajectory("smoother, GPS removed in the outage windows",
                                         SmootherTrajectory(r.outage->solution)));
  return tracks;
}

// ---- the side-by-side comparison ---------------------------------------------------------

const std::vector<std::pair<std::string, std::string>>& ComparisonColumns() {
  static const std::vector<std::pair<std::string, std::string>> cols = {
      {"raw_mag", "raw mag"},  {"calibrated_mag", "cal. mag"}, {"gyro", "gyro"},
      {"filter", "filter"},    {"vn100_yaw", "VN-100"},        {"dead_reckoning", "DR"},
      {"smoother", "smoother"}};
  return cols;
}

nlohmann::json ComparisonJson(const nlohmann::json& metrics) {
  nlohmann::json rows = nlohmann::json::array();
  auto row = [&](const std::string& key, const std::string& label, const nlohmann::json& values) {
    bool any = false;
    for (const auto& [k, v] : values.items()) any = any || v.is_number();
    if (any) rows.push_back({{"key", key}, {"label", label}, {"values", values}});
  };
  nlohmann::json rms = nlohmann::json::object(), offset = nlohmann::json::object();
  if (metrics.contains("heading_error_deg"))
    for (const auto& [name, e] : metrics["heading_error_deg"].items()) {
      rms[name] = e.value("rms_deg", nlohmann::json());
      offset[name] = e.value("offset_deg", nlohmann::json());
    }
  row("heading_rms_deg", "heading RMS vs GPS course (deg)", rms);
  row("heading_offset_deg", "  constant offset removed (deg)", offset);
  nlohmann::json at_axle = nlohmann::json::object();
  if (metrics.contains("heading_error_at_axle_deg"))
    for (const auto& [name, e] : metrics["heading_error_at_axle_deg"].items())
      at_axle[name] = e.value("rms_deg", nlohmann::json());
  row("heading_at_axle_rms_deg", "  the same vs the rear axle's course (deg)", at_axle);
  if (metrics.contains("gps_outage")) {
    const auto& o = metrics["gps_outage"];
    const std::string what = "GPS outage " + Printf("%.0f", o.value("length_s", 0.0)) + " s/" +
                             Printf("%.0f", o.value("period_s", 0.0)) + " s: ";
    auto pair = [&](const char* field) {
      return nlohmann::json{{"dead_reckoning", o["dead_reckoning"].value(field, nlohmann::json())},
                            {"smoother", o["smoother"].value(field, nlohmann::json())}};
    };
    row("outage_rms_m", what + "position RMS (m)", pair("rms_m"));
    row("outage_max_m", what + "position max (m)", pair("max_m"));
    row("outage_percent", what + "mean % of distance", pair("mean_percent_of_distance"));
  }
  if (metrics.contains("return_to_start")) {
    const auto& r = metrics["return_to_start"];
    row("return_to_start_m", "return-to-start error (m)",
        {{"dead_reckoning", r.value("baseline_dead_reckoning_m", nlohmann::json())},
         {"smoother", r.value("smoother_m", nlohmann::json())}});
  }
  if (metrics.contains("dead_reckoning")) {
    const auto& d = metrics["dead_reckoning"]["accel_speed"];
    row("dr_60_s_m", "dead reckoning vs GPS after 60 s (m)",
        {{"dead_reckoning", d.value("error_at_60_s_m", nlohmann::json())}});
    row("dr_120_s_m", "dead reckoning vs GPS after 120 s (m)",
        {{"dead_reckoning", d.value("error_at_120_s_m", nlohmann::json())}});
    row("dr_end_m", "dead reckoning vs GPS at the end (m)",
        {{"dead_reckoning", d.value("error_at_end_m", nlohmann::json())}});
  }
  nlohmann::json cols = nlohmann::json::array();
  for (const auto& [key, label] : ComparisonColumns())
    cols.push_back({{"key", key}, {"label", label}});
  return {{"columns", cols}, {"rows", rows}};
}

std::string Cell(const nlohmann::json& values, const std::string& key) {
  if (!values.contains(key) || !values[key].is_number()) return "";
  return Printf("%.2f", values[key].get<double>());
}

// Columns that have at least one number.
std::vector<std::pair<std::string, std::string>> UsedColumns(const nlohmann::json& cmp) {
  std::vector<std::pair<std::string, std::string>> used;
  for (const auto& c : cmp["columns"]) {
    const std::string key = c["key"];
    bool any = false;
    for (const auto& r : cmp["rows"]) any = any || !Cell(r["values"], key).empty();
    if (any) used.push_back({key, c["label"]});
  }
  return used;
}

std::string ComparisonText(const nlohmann::json& cmp) {
  const auto cols = UsedColumns(cmp);
  size_t label_w = 6;
  for (const auto& r : cmp["rows"])
    label_w = std::max(label_w, r["label"].get<std::string>().size());
  std::ostringstream out;
  auto pad = [](const std::string& s, size_t w, bool right) {
    const size_t n = s.size() < w ? w - s.size() : 0;
    return right ? std::string(n, ' ') + s : s + std::string(n, ' ');
  };
  out << pad("", label_w, false);
  for (const auto& c : cols) out << "  " << pad(c.second, 9, true);
  out << "\n";
  for (const auto& r : cmp["rows"]) {
    out << pad(r["label"], label_w, false);
    for (const auto& c : cols) {
      const std::string v = Cell(r["values"], c.first);
      out << "  " << pad(v.empty() ? "-" : v, 9, true);
    }
    out << "\n";
  }
  return out.str();
}

ReportTable ComparisonTable(const nlohmann::json& cmp) {
  ReportTable t;
  t.id = "comparison";
  t.caption = "Every estimator on the same data (the numbers of summary.json metrics.comparison)";
  const auto cols = UsedColumns(cmp);
  t.header.push_back("metric");
  for (const auto& c : cols) t.header.push_back(c.second);
  for (const auto& r : cmp["rows"]) {
    std::vector<std::string> row{r["label"]};
    for (const auto& c : cols) row.push_back(Cell(r["values"], c.first));
    t.rows.push_back(row);
  }
  return t;
}

// ---- report --------------------------------------------------------------------------------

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

Calibration ZeroSigma() {
  Calibration s;
  s.soft_iron.setZero();
  s.velocity_scale = 0;
  return s;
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

Report BuildReport(const JobRequest& request, const Results& r, const nlohmann::json& summary,
                   const nlohmann::json* comparison) {
  Report rep;
  rep.title =
      "navfuse " + request.command + " — " +
      (request.inputs.empty() ? std::string("drive")
                              : std::filesystem::path(request.inputs.front()).filename().string());
  rep.subtitle = request.command_line.empty() ? request.command : request.command_line;
  const Drive& drive = *r.drive;

  ReportSection overview{"overview", "Overview", {}};
  std::string inputs;
  for (const auto& s : summary["inputs"])
    inputs += (inputs.empty() ? "" : ", ") + s.get<std::string>();
  overview.items.push_back(ReportText{
      "Recording: " + inputs + ". " + std::to_string(drive.imu.size()) + " IMU samples and " +
      std::to_string(drive.gps.size()) + " GPS fixes over " + Duration(drive) + "; " +
      std::to_string(drive.rejects.size()) + " lines rejected by the readers."});
  overview.items.push_back(
      ReportText{"Magnetometer calibration for the baseline: " + r.choice.source + "."});
  if (comparison) overview.items.push_back(ComparisonTable(*comparison));
  rep.sections.push_back(overview);

  ReportSection est{"estimates", "Estimates with 1σ", {}};
  if (r.smoother) {
    est.items.push_back(ReportText{"Smoother: every quantity jointly from the whole drive."});
    ReportTable t = CalibrationTable(r.smoother->calibration, &r.smoother->sigma, nullptr,
                                     "estimates-smoother");
    t.caption = "smoother";
    est.items.push_back(t);
    est.items.push_back(ReportText{VelocityScaleNote(drive, request.smoother_options)});
  }
  if (r.baseline) {
    ReportTable t = CalibrationTable(r.baseline->calibration, &r.baseline->sigma, nullptr,
                                     "estimates-baseline");
    t.caption = "baseline (classical method)";
    est.items.push_back(t);
  }
  if (r.choice.have_circles && !r.baseline) {
    ReportTable t =
        CalibrationTable(r.choice.calibration, &r.choice.sigma, nullptr, "estimates-circles");
    t.caption = "ellipse fit on the circles";
    est.items.push_back(t);
  }
  if (!est.items.empty()) rep.sections.push_back(est);

  const ReportData data = MakeReportData(r);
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
    if (!s->items.empty()) rep.sections.push_back(*s);

  ReportSection metrics{"metrics", "All metrics", {}};
  metrics.items.push_back(
      JsonColumnsTable("metrics-table", "summary.json metrics, flattened",
                       {{"value", summary.value("metrics", nlohmann::json::object())}}));
  rep.sections.push_back(metrics);

  if (!summary["flags"].empty()) {
    ReportSection fl{"flags", "Data flags", {}};
    fl.items.push_back(ReportText{
        "What data screening found before the estimators ran, and what was done about it. "
        "The spans are shaded red on the time plots."});
    ReportTable t;
    t.id = "flags-table";
    t.header = {"kind", "from (s)", "to (s)", "what"};
    const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
    for (const auto& f : summary["flags"]) {
      auto rel = [&](const char* key) {
        return f.contains(key) && f[key].is_number() ? Printf("%.1f", f[key].get<double>() - t0)
                                                     : std::string();
      };
      t.rows.push_back(
          {f.value("kind", ""), rel("t_begin_s"), rel("t_end_s"), f.value("detail", "")});
    }
    fl.items.push_back(t);
    rep.sections.push_back(fl);
  }
  if (!summary["notes"].empty()) {
    ReportSection notes{"notes", "Notes", {}};
    for (const auto& n : summary["notes"]) notes.items.push_back(ReportText{n.get<std::string>()});
    rep.sections.push_back(notes);
  }
  rep.options = summary.value("options", nlohmann::json::object());
  return rep;
}

// ---- metrics of the smoother -----------------------------------------------------------------

nlohmann::json SmootherMetrics(const SmootherResult& r, const BaselineResult* baseline,
                               const OutageResult* out, const JobRequest& request) {
  nlohmann::json metrics = baseline ? BaselineMetricsJson(*baseline) : nlohmann::json::object();
  if (baseline && baseline->has_gps) {
    std::vector<double> t, h;
    for (const SmootherKnot& k : r.knots) {
      t.push_back(k.t_s);
      h.push_back(k.heading_rad);
    }
    const double vmin = request.filter_options.min_course_speed_m_s;
    metrics["heading_error_deg"]["smoother"] =
        HeadingErrorToJson(HeadingErrorAgainstCourse(t, h, baseline->gps, vmin));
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
    const BaselineSeries& b = baseline->series;
    nlohmann::json& at_axle = metrics["heading_error_at_axle_deg"];
    for (const auto& [name, heading] : HeadingEstimates(b))
      at_axle[name] = HeadingErrorToJson(
          HeadingErrorAgainstAxleCourse(b.t_s, *heading, baseline->gps, vmin, axle));
    at_axle["smoother"] =
        HeadingErrorToJson(HeadingErrorAgainstAxleCourse(t, h, baseline->gps, vmin, axle));
    metrics["heading_error_at_axle_note"] = Printf(
        "heading against the GPS course of the rear axle: each fix at t - %.3f s (the time "
        "offset), its course less the lead of the antenna %.2f m ahead in turns, atan(omega "
        "x_a / V), with the smoother's offset, arm and yaw rate; one constant offset removed "
        "per estimator",
        axle.time_offset_s, axle.antenna_x_m);
  }
  nlohmann::json rts = {{"smoother_m", JsonNumber(ReturnToStartError(r))}};
  if (baseline && !baseline->series.dr_east_m.empty()) {
    // From the first dead-reckoned epoch (before alignment the track is NaN).
    const auto& e = baseline->series.dr_east_m;
    const auto& n = baseline->series.dr_north_m;
    size_t k0 = 0;
    while (k0 < e.size() && !std::isfinite(e[k0])) ++k0;
    if (k0 < e.size())
      rts["baseline_dead_reckoning_m"] = JsonNumber(std::hypot(e.back() - e[k0], n.back() - n[k0]));
  }
  if (out && !out->solution.knots.empty())
    rts["smoother_with_outages_m"] = JsonNumber(ReturnToStartError(out->solution));
  metrics["return_to_start"] = rts;
  if (out) {
    nlohmann::json windows = nlohmann::json::array(), per = nlohmann::json::array();
    for (const OutageWindow& w : out->windows) {
      windows.push_back({w.start_s, w.end_s});
      per.push_back({{"start_s", w.start_s},
                     {"end_s", w.end_s},
                     {"fixes", w.fixes},
                     {"distance_m", w.distance_m},
                     {"smoother",
                      {{"rms_m", JsonNumber(w.rms_m)},
                       {"max_m", JsonNumber(w.max_m)},
                       {"percent_of_distance", JsonNumber(w.percent_of_distance)}}},
                     {"dead_reckoning",
                      {{"rms_m", JsonNumber(w.dr_rms_m)},
                       {"max_m", JsonNumber(w.dr_max_m)},
                       {"percent_of_distance", JsonNumber(w.dr_percent_of_distance)}}}});
    }
    metrics["gps_outage"] = {{"length_s", request.outage.length_s},
                             {"period_s", request.outage.period_s},
                             {"windows_s", windows},
                             {"smoother",
                              {{"rms_m", JsonNumber(out->rms_m)},
                               {"max_m", JsonNumber(out->max_m)},
                               {"mean_percent_of_distance", JsonNumber(out->mean_percent)}}},
                             {"dead_reckoning",
                              {{"rms_m", JsonNumber(out->dr_rms_m)},
                               {"max_m", JsonNumber(out->dr_max_m)},
                               {"mean_percent_of_distance", JsonNumber(out->dr_mean_percent)},
                               {"method", out->dead_reckoning_method}}},
                             {"per_window", per},
                             {"solver",
                              {{"iterations", out->solution.iterations},
                               {"wall_seconds", out->solution.wall_s},
                               {"termination", out->solution.termination}}}};
  }
  metrics["lateral_bias_m_s2"] = {{"value", r.lateral_bias_m_s2},
                                  {"sigma", JsonNumber(r.lateral_bias_sigma_m_s2)}};
  metrics["accel_x_arm_m"] = {{"value", JsonNumber(r.accel_x_arm_m)},
                              {"sigma", JsonNumber(r.accel_x_arm_sigma_m)}};
  metrics["horizontal_field_gauss"] = JsonNumber(r.horizontal_field_gauss);
  const FieldResidualStats& fr = r.field_residual;
  metrics["field_residual"] = {
      {"knots", fr.samples},
      {"sd_along_gauss", JsonNumber(fr.sd_along_gauss)},
      {"sd_across_gauss", JsonNumber(fr.sd_across_gauss)},
      {"correlation_m", JsonNumber(fr.correlation_m)},
      {"sill_gauss", JsonNumber(std::sqrt(fr.sill_gauss2))},
      {"nugget_gauss", JsonNumber(std::sqrt(fr.nugget_gauss2))},
      {"note",
       "the magnetometer's corrected, levelled field minus the Earth field the smoothed heading "
       "gives, along magnetic north and across it, at the knots whose factor was used (robust sd, "
       "gauss); its along-road correlation from the across component's semivariogram on "
       "straights, fitted as nugget + sill (1 - exp(-d / correlation_m)); per knot in "
       "trajectory.csv"}};
  metrics["stationary_knots"] = r.stationary_knots;
  return metrics;
}

nlohmann::json SmootherSolverJson(const SmootherResult& r, const SmootherOptions& o,
                                  const std::string& cal_source) {
  return {{"method", "Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY (SuiteSparse CHOLMOD)"},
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

// Screening (estimator/screening/screening.h) cleans what it can and flags it; the longitude
// sign lost by some exports is put back (estimator/screening/handedness.h) before anything uses
// the fixes.
Drive PrepareDrive(const Drive& in, std::vector<std::string>* notes, std::vector<DataFlag>* flags,
                   HandednessResult* handedness) {
  ScreenedDrive screened;
  Drive d = in;
  if (ScreenDrive(in, ScreeningOptions(), &screened).ok()) {
    d = std::move(screened.drive);
    *flags = std::move(screened.flags);
  }
  *handedness = MendGpsHandedness(&d);
  if (handedness->mirrored)
    notes->push_back("GPS longitudes negated: the track mirrored the gyro's turns" +
                     Printf(" (correlation %.2f over %zu turn samples)", handedness->correlation,
                            handedness->pairs));
  return d;
}

// The fields every job's summary.json starts with.
Summary StartSummary(const std::string& command, const Drive& drive, const JobRequest& request,
                     const Calibration& calibration, const Calibration& sigma) {
  Summary s;
  s.command = command;
  s.inputs = Inputs(drive, request);
  s.calibration = calibration;
  s.has_sigma = true;
  s.sigma = sigma;
  return s;
}

// The baseline's CSVs (WriteBaselineCsvs) that exist in dir.
void AddBaselineFiles(const std::string& dir, std::vector<std::string>* written) {
  for (const char* f : {"trajectory.csv", "headings.csv", "velocity.csv", "lateral.csv"})
    if (std::filesystem::exists(dir + "/" + f)) written->push_back(dir + "/" + f);
}

// "data flags: gps_jump x3, imu_gap x1 (summary.json flags, report)" or nothing.
std::string FlagsLine(const std::vector<DataFlag>& flags) {
  if (flags.empty()) return "";
  std::vector<std::pair<std::string, int>> counts;
  for (const DataFlag& f : flags) {
    auto it = std::find_if(counts.begin(), counts.end(),
                           [&](const auto& c) { return c.first == f.kind; });
    if (it == counts.end())
      counts.push_back({f.kind, 1});
    else
      ++it->second;
  }
  std::string line = "data flags:";
  for (size_t i = 0; i < counts.size(); ++i)
    line += (i ? ", " : " ") + counts[i].first + " x" + std::to_string(counts[i].second);
  return line + " (summary.json flags, report)\n";
}

// The last lines of every job's terminal text: the data flags, what was written, the report.
std::string ClosingLines(const std::vector<DataFlag>& flags, size_t files, const std::string& dir,
                         const std::string& what, const std::string& report) {
  return FlagsLine(flags) + "wrote " + std::to_string(files) + " files into " + dir + what + "\n" +
         "report: " + report + "\n";
}

Status WriteSummary(const Summary& s, const JobRequest& request, FileList* files, JobOutput* out) {
  out->summary = SummaryToJson(s);
  const std::string path = request.out_dir + "/summary.json";
  Status st = WriteJsonFile(out->summary, path);
  if (st.ok()) files->Add(path);
  return st;
}

Status WriteReport(const JobRequest& request, const Results& r, const nlohmann::json& summary,
                   const nlohmann::json* comparison, FileList* files, JobOutput* out) {
  const std::string path = request.out_dir + "/report.html";
  Status st = WriteReportHtml(BuildReport(request, r, summary, comparison), path);
  if (!st.ok()) return st;
  files->Add(path);
  out->report_path = path;
  return Status::Ok();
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

// smooth and compare.
Status RunSmootherJob(const Drive& input, const JobRequest& request, bool compare, JobOutput* out) {
  std::vector<std::string> notes;
  std::vector<DataFlag> flags;
  HandednessResult handedness;
  const Drive drive = PrepareDrive(input, &notes, &flags, &handedness);
  Results res;
  res.flags = flags;
  res.drive = &drive;
  res.choice = ChooseCalibration(drive, request);

  std::unique_ptr<SmootherPrior> prior;
  if (request.calibration) {
    prior = std::make_unique<SmootherPrior>();
    prior->calibration = request.calibration->calibration;
    prior->sigma = request.calibration->sigma;
  }
  BaselineResult baseline;
  const Status baseline_status =
      RunBaseline(drive, res.choice.calibration, request.filter_options, &baseline);
  const bool have_baseline = baseline_status.ok();
  if (have_baseline) res.baseline = &baseline;
  const SmootherInitialValues initial = InitialValuesFromBaseline(baseline, baseline_status);

  SmootherResult sm;
  Status st =
      RunSmoother(drive, request.smoother_options, prior.get(), &initial, request.progress, &sm);
  if (!st.ok()) return st;
  res.smoother = &sm;

  OutageResult outage;
  if (request.outage_enabled) {
    DeadReckoningTrack dr;
    if (have_baseline) {
      dr.t_s = baseline.series.t_s;
      dr.east_m = baseline.series.dr_east_m;
      dr.north_m = baseline.series.dr_north_m;
    }
    Status os = EvaluateOutages(drive, request.smoother_options, prior.get(), &initial,
                                request.outage, dr, request.progress, &outage);
    if (os.ok()) {
      res.outage = &outage;
      for (const OutageWindow& w : outage.windows)
        res.outage_windows.push_back({w.start_s, w.end_s});
    } else {
      notes.push_back("outage evaluation skipped: " + os.message());
    }
  }

  FileList files(request.out_dir);
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  std::string path = request.out_dir + "/trajectory.csv";
  if (!(st = WriteTrajectoryCsv(SmootherTrajectory(sm), path)).ok()) return st;
  files.Add(path);
  if (res.outage) {
    if (!(st = MakeDir(request.out_dir + "/outage")).ok()) return st;
    path = request.out_dir + "/outage/trajectory.csv";
    if (!(st = WriteTrajectoryCsv(SmootherTrajectory(outage.solution), path)).ok()) return st;
    files.Add(path);
  }
  std::vector<std::string> written;
  st = WriteCalibrationExports(sm.calibration, &sm.sigma, SmootherProvenance(sm, drive, request),
                               request.out_dir, &written);
  if (!st.ok()) return st;
  if (res.choice.have_circles) {
    const std::string dir = request.out_dir + "/circles";
    if (!(st = MakeDir(dir)).ok()) return st;
    st = WriteCalibrationExports(res.choice.calibration, &res.choice.sigma,
                                 CirclesProvenance(res.choice.circles, drive, request), dir,
                                 &written);
    if (!st.ok()) return st;
  }
  if (have_baseline) {
    const std::string dir = request.out_dir + "/baseline";
    if (!(st = MakeDir(dir)).ok()) return st;
    if (!(st = WriteBaselineCsvs(baseline, dir)).ok()) return st;
    AddBaselineFiles(dir, &written);
  }
  if (!(st = WriteTrackExports(MakeTracks(res), request.out_dir, &written)).ok()) return st;
  files.AddAll(written);

  Summary s =
      StartSummary(compare ? "compare" : "smooth", drive, request, sm.calibration, sm.sigma);
  s.metrics = SmootherMetrics(sm, res.baseline, res.outage, request);
  const nlohmann::json comparison = ComparisonJson(s.metrics);
  s.metrics["comparison"] = comparison;
  s.solver = SmootherSolverJson(sm, request.smoother_options,
                                request.calibration
                                    ? request.calibration->path
                                    : "none (" + res.choice.source + " used by the baseline only)");
  s.options = {{"smoother", SmootherOptionsToJson(request.smoother_options)},
               {"filter", FilterOptionsToJson(request.filter_options)},
               {"calibration", CalibrationOptionsToJson(request.calibration_options)},
               {"outage", request.outage_enabled ? request.outage_text : "off"}};
  s.notes = notes;
  s.flags = FlagsToJson(flags);
  s.notes.insert(s.notes.end(), sm.notes.begin(), sm.notes.end());
  if (have_baseline)
    for (const std::string& n : baseline.notes) s.notes.push_back("baseline: " + n);
  s.notes.push_back("baseline calibration: " + res.choice.source);
  if (!(st = WriteSummary(s, request, &files, out)).ok()) return st;
  if (!(st = WriteReport(request, res, out->summary, &comparison, &files, out)).ok()) return st;
  out->files = files.files();

  std::ostringstream t;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s after %d iterations, %.2f s\n", sm.termination.c_str(),
                sm.iterations, sm.wall_s);
  t << buf << CalibrationLines(sm.calibration, sm.sigma);
  if (compare) {
    t << "\n" << ComparisonText(comparison) << "\n";
  } else {
    if (s.metrics.contains("heading_error_deg")) {
      // Against the GPS course, and against that course moved to the rear axle.
      const nlohmann::json none = nlohmann::json::object();
      const nlohmann::json& axle = s.metrics.contains("heading_error_at_axle_deg")
                                       ? s.metrics["heading_error_at_axle_deg"]
                                       : none;
      t << "heading error against GPS course (RMS deg; at the rear axle):\n";
      for (const auto& [name, e] : s.metrics["heading_error_deg"].items())
        if (e.contains("rms_deg") && e["rms_deg"].is_number()) {
          const double at = axle.contains(name) && axle[name].contains("rms_deg") &&
                                    axle[name]["rms_deg"].is_number()
                                ? axle[name]["rms_deg"].get<double>()
                                : kNaN;
          std::snprintf(buf, sizeof buf, "  %-15s %7.2f %7.2f\n", name.c_str(),
                        e["rms_deg"].get<double>(), at);
          t << buf;
        }
    }
    if (res.outage) {
      std::snprintf(buf, sizeof buf,
                    "GPS outages %.0f s every %.0f s (%zu windows): smoother RMS %.1f m max %.1f "
                    "m; dead reckoning RMS %.1f m max %.1f m\n",
                    request.outage.length_s, request.outage.period_s, outage.windows.size(),
                    outage.rms_m, outage.max_m, outage.dr_rms_m, outage.dr_max_m);
      t << buf;
    }
  }
  t << ClosingLines(flags, files.files().size(), request.out_dir, "", out->report_path);
  out->text = t.str();
  return Status::Ok();
}

}  // namespace

Status ReadCalibrationFile(const std::string& path, CalibrationFile* out) {
  std::ifstream f(path);
  if (!f) return Status::Error(path + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  nlohmann::json j;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    Status st = YamlToJson(text, &j);
    if (!st.ok()) return Status::Error(path + ": " + st.message());
  } else {
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      return Status::Error(path + ": not JSON: " + e.what());
    }
  }
  out->path = path;
  out->calibration = Calibration();
  out->sigma = ZeroSigma();
  out->sigma.hard_iron_gauss.setZero();
  const std::string err = CalibrationFromJson(j, &out->calibration, &out->sigma);
  if (!err.empty()) return Status::Error(path + ": " + err);
  if (!out->calibration.hard_iron_gauss.allFinite() || !out->calibration.soft_iron.allFinite() ||
      std::abs(out->calibration.soft_iron.determinant()) < 1e-9)
    return Status::Error(path + ": the calibration is not usable (NaN or singular soft iron)");
  return Status::Ok();
}

bool ParseOutageSpec(const std::string& text, OutageOptions* o, bool* enabled) {
  if (text == "off" || text == "0" || text == "none") {
    *enabled = false;
    return true;
  }
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    size_t used = 0;
    const double len = std::stod(text.substr(0, colon), &used);
    if (used != colon) return false;
    const std::string rest = text.substr(colon + 1);
    const double period = std::stod(rest, &used);
    if (used != rest.size()) return false;
    if (!(len > 0 && period > len)) return false;
    o->length_s = len;
    o->period_s = period;
  } catch (...) {
    return false;
  }
  *enabled = true;
  return true;
}

Status RunCalibrateJob(const Drive& input, const JobRequest& request, JobOutput* out) {
  std::vector<std::string> notes;
  std::vector<DataFlag> flags;
  HandednessResult handedness;
  const Drive drive = PrepareDrive(input, &notes, &flags, &handedness);
  MagCalibrationResult r;
  Status st = CalibrateMagnetometer(drive, request.calibration_options, &r);
  if (!st.ok()) return st;
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  std::vector<std::string> written;
  st = WriteCalibrationExports(r.calibration, &r.sigma, CirclesProvenance(r, drive, request),
                               request.out_dir, &written);
  if (!st.ok()) return st;
  files.AddAll(written);

  Summary s = StartSummary("calibrate", drive, request, r.calibration, r.sigma);
  s.metrics = MagCalibrationMetricsJson(r);
  s.solver = {{"method",
               "direct least-squares ellipse fit (Halir-Flusser), algebraic ellipsoid fit; sigma "
               "by moving-block bootstrap"},
              {"bootstrap_replicates", r.bootstrap_used}};
  s.options = CalibrationOptionsToJson(request.calibration_options);
  s.notes = notes;
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  s.flags = FlagsToJson(flags);
  if (!(st = WriteSummary(s, request, &files, out)).ok()) return st;

  Results res;
  res.drive = &drive;
  res.choice.have_circles = true;
  res.choice.circles = r;
  res.choice.calibration = r.calibration;
  res.choice.sigma = r.sigma;
  res.choice.source = "ellipse fit on the circles found in the recording";
  res.flags = flags;
  if (!(st = WriteReport(request, res, out->summary, nullptr, &files, out)).ok()) return st;
  out->files = files.files();

  const Eigen::Vector3d& b = r.calibration.hard_iron_gauss;
  const Eigen::Vector3d& sb = r.sigma.hard_iron_gauss;
  const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
  std::ostringstream t;
  char buf[256];
  std::snprintf(buf, sizeof buf, "circles: %.1f s to %.1f s (%.2f turns)\n",
                r.circles.t_begin_s - t0, r.circles.t_end_s - t0, r.ellipse.heading_sweep_turns);
  t << buf;
  std::snprintf(buf, sizeof buf, "hard iron (G): %.4f %.4f %.4f  (sigma %.4f %.4f %.4f)\n", b.x(),
                b.y(), b.z(), sb.x(), sb.y(), sb.z());
  t << buf;
  std::snprintf(
      buf, sizeof buf, "ellipse: axis ratio %.3f, tilt %.1f deg, field %.4f G, residual %.2f%%\n",
      r.ellipse.semi_minor_gauss / r.ellipse.semi_major_gauss, r.ellipse.tilt_rad * kRadToDeg,
      r.ellipse.field_gauss, 100 * r.ellipse.residual_rel);
  t << buf;
  t << ClosingLines(flags, files.files().size(), request.out_dir,
                    " (calibration.json/.yaml, VN-100 script, ArduPilot, PX4, MATLAB)",
                    out->report_path);
  out->text = t.str();
  return Status::Ok();
}

Status RunFilterJob(const Drive& input, const JobRequest& request, JobOutput* out) {
  std::vector<std::string> notes;
  std::vector<DataFlag> flags;
  HandednessResult handedness;
  const Drive drive = PrepareDrive(input, &notes, &flags, &handedness);
  Results res;
  res.flags = flags;
  res.drive = &drive;
  res.choice = ChooseCalibration(drive, request);
  BaselineResult r;
  Status st = RunBaseline(drive, res.choice.calibration, request.filter_options, &r);
  if (!st.ok()) return st;
  res.baseline = &r;
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  if (!(st = WriteBaselineCsvs(r, request.out_dir)).ok()) return st;
  std::vector<std::string> written;
  AddBaselineFiles(request.out_dir, &written);
  if (!(st = WriteTrackExports(MakeTracks(res), request.out_dir, &written)).ok()) return st;
  files.AddAll(written);

  Summary s = StartSummary("filter", drive, request, r.calibration, r.sigma);
  s.metrics = BaselineMetricsJson(r);
  s.solver = {{"method", "complementary filter (causal, first order)"},
              {"calibration_source", res.choice.source}};
  s.options = FilterOptionsToJson(request.filter_options);
  s.notes = notes;
  s.flags = FlagsToJson(flags);
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  s.notes.push_back("calibration: " + res.choice.source);
  if (!(st = WriteSummary(s, request, &files, out)).ok()) return st;
  const nlohmann::json comparison = ComparisonJson(s.metrics);
  if (!(st = WriteReport(request, res, out->summary, &comparison, &files, out)).ok()) return st;
  out->files = files.files();

  std::ostringstream t;
  char buf[256];
  t << "heading error against GPS course (RMS deg, offset deg):\n";
  for (const auto& [name, e] : r.heading_errors) {
    std::snprintf(buf, sizeof buf, "  %-15s %7.2f %8.2f  (%zu fixes)\n", name.c_str(), e.rms_deg,
                  e.offset_deg, e.count);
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
  t << ClosingLines(flags, files.files().size(), request.out_dir, "", out->report_path);
  out->text = t.str();
  return Status::Ok();
}

Status RunSmoothJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return RunSmootherJob(drive, request, false, out);
}

Status RunCompareJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return RunSmootherJob(drive, request, true, out);
}

}  // namespace navfuse
