#include "estimator/outputs/report_data.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "drivers/format.h"
#include "estimator/common/attitude.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "estimator/outputs/summary.h"

namespace navfuse {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Degrees wrapped into (-180, 180].
double Wrap180(double deg) { return WrapAngle(deg / kRadToDeg) * kRadToDeg; }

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

// Magnetometer in the body frame, raw and corrected by the best calibration at hand.
void AddMagnetometer(const JobResults& r, ReportData* d) {
  const Calibration& cal =
      r.smoother ? r.smoother->calibration : r.baseline_calibration.calibration;
  for (const ImuSample& s : r.drive->imu) {
    if (!s.mag_gauss.allFinite()) continue;
    d->mag_t_s.push_back(s.t_s);
    d->mag_raw_x_gauss.push_back(s.mag_gauss.x());
    d->mag_raw_y_gauss.push_back(s.mag_gauss.y());
    // Levelled by the sample's roll/pitch, as the heading uses it: in the body frame a pitched
    // IMU sees part of the vertical field on x, and the circle would sit off the origin.
    double roll = 0, pitch = 0;
    SampleTilt(s, &roll, &pitch);
    const Eigen::Vector3d c =
        LevelRotation(roll, pitch) * (cal.soft_iron * (s.mag_gauss - cal.hard_iron_gauss));
    d->mag_cal_x_gauss.push_back(c.x());
    d->mag_cal_y_gauss.push_back(c.y());
  }
}

// The calibration circles, the outage windows and the flagged spans.
void AddSpans(const JobResults& r, const nlohmann::json& flags, ReportData* d) {
  const BaselineCalibration& c = r.baseline_calibration;
  if (c.have_circles)
    d->calibration_windows.push_back({c.circles.circles.t_begin_s, c.circles.circles.t_end_s});
  if (r.outage)
    for (const OutageWindow& w : r.outage->windows) d->gps_outages.push_back({w.start_s, w.end_s});
  // A single bad fix is an instant: drawn 2 s wide so that it shows.
  for (const auto& f : flags) {
    const std::string kind = f.value("kind", "");
    const double t0 = NumberAt(f, "t_begin_s"), t1 = NumberAt(f, "t_end_s");
    // Whole-drive facts are not spans; samples re-ordered by the reader are harmless, and the
    // reader's notes (not a span) say where.
    if (std::isfinite(t0) && std::isfinite(t1) && kind != "no_circles" && kind != "no_gps" &&
        kind != "never_moves" && kind != "out_of_order")
      d->flagged.push_back({std::min(t0, t1 - 1.0), std::max(t1, t0 + 1.0)});
  }
}

// Colours kept by each estimator in every heading figure.
const char* kCourseColor = "#444444";
const char* kFilterColor = "#1f77b4";
const char* kSmootherColor = "#2ca02c";
const char* kVnColor = "#9467bd";
const char* kMagCalColor = "#ff7f0e";
const char* kMagRawColor = "#7f7f7f";
const char* kGyroColor = "#8c564b";

TimeSeries Colored(TimeSeries s, const char* color) {
  s.color = color;
  return s;
}

// The lab's headings (raw and, where a calibration exists, calibrated magnetometer, gyro,
// filter), the VN-100's with its constant offset applied, and the GPS course.
void AddBaselineHeadings(const BaselineResult& b, bool have_calibration, ReportData* d) {
  const BaselineSeries& s = b.series;
  d->heading_sources_deg.push_back(Colored(
      Series("magnetometer, raw", s.t_s, s.mag_heading_raw_rad, kRadToDeg, true), kMagRawColor));
  if (have_calibration)
    d->heading_sources_deg.push_back(
        Colored(Series("magnetometer, calibrated", s.t_s, s.mag_heading_cal_rad, kRadToDeg, true),
                kMagCalColor));
  d->heading_sources_deg.push_back(
      Colored(Series("gyro", s.t_s, s.gyro_heading_rad, kRadToDeg, true), kGyroColor));
  const TimeSeries filter = Colored(
      Series("complementary filter", s.t_s, s.filter_heading_rad, kRadToDeg, true), kFilterColor);
  d->heading_sources_deg.push_back(filter);
  if (b.has_gps) {
    TimeSeries course = Series("GPS course", b.gps.t_s, b.gps.course_rad, kRadToDeg, true);
    course.markers = true;
    d->heading_deg.push_back(Colored(course, kCourseColor));
  }
  d->heading_deg.push_back(filter);
  if (AnyFinite(s.vn_yaw_rad)) {
    // The sensor's yaw is against its own idea of north: drawn with the constant offset the
    // metrics remove, so that its shape can be compared.
    const auto it = b.heading_errors.find("vn100_yaw");
    const double off = it != b.heading_errors.end() && std::isfinite(it->second.offset_deg)
                           ? it->second.offset_deg
                           : 0.0;
    TimeSeries vn = Series("VN-100 yaw (" + Printf("%+.1f", -off) + " deg offset applied)", s.t_s,
                           s.vn_yaw_rad, kRadToDeg, true);
    for (double& v : vn.value) v = Wrap360(v - off);
    d->heading_deg.push_back(Colored(vn, kVnColor));
  }
}

// A heading series (degrees) at time t, interpolated along the shorter arc between the samples
// either side; NaN outside the series or across a gap of more than max_gap_s.
double HeadingAt(const TimeSeries& s, double t, double max_gap_s) {
  const auto it = std::upper_bound(s.t_s.begin(), s.t_s.end(), t);
  if (it == s.t_s.end() || it == s.t_s.begin()) return kNaN;
  const size_t k = static_cast<size_t>(it - s.t_s.begin());
  const double t0 = s.t_s[k - 1], t1 = s.t_s[k];
  if (t1 - t0 > max_gap_s) return kNaN;
  const double a0 = s.value[k - 1], a1 = s.value[k];
  const double f = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
  return a0 + f * Wrap180(a1 - a0);
}

// Each estimator's heading minus the GPS course at the fixes faster than min_speed_m_s (slower,
// the course is noise), wrapped to (-180, 180]; a gap of more than 3 s between such fixes
// breaks the line.
void AddHeadingErrors(const BaselineResult& b, double min_speed_m_s, ReportData* d) {
  if (!b.has_gps) return;
  std::vector<const TimeSeries*> estimates;
  for (const TimeSeries& s : d->heading_deg)
    if (s.name != "GPS course") estimates.push_back(&s);
  for (const TimeSeries& s : d->heading_sources_deg)
    if (s.name == "magnetometer, calibrated") estimates.push_back(&s);
  for (const TimeSeries* s : estimates) {
    TimeSeries e;
    e.name = s->name;
    e.color = s->color;
    double last_t = kNaN;
    for (size_t i = 0; i < b.gps.t_s.size(); ++i) {
      const double course = b.gps.course_rad[i] * kRadToDeg;
      if (!std::isfinite(course) || !(b.gps.speed_m_s[i] >= min_speed_m_s)) continue;
      const double t = b.gps.t_s[i];
      const double h = HeadingAt(*s, t, 1.0);
      if (!std::isfinite(h)) continue;
      if (std::isfinite(last_t) && t - last_t > 3.0) {
        e.t_s.push_back(0.5 * (t + last_t));
        e.value.push_back(kNaN);
      }
      e.t_s.push_back(t);
      e.value.push_back(Wrap180(h - course));
      last_t = t;
    }
    if (!e.t_s.empty()) d->heading_error_deg.push_back(std::move(e));
  }
}

// Speeds, lateral acceleration, x_c and the tracks (in the frame `to`) of the baseline.
void AddBaselineMotion(const BaselineResult& b, const LocalFrame& to, ReportData* d) {
  const BaselineSeries& s = b.series;
  if (b.has_gps) {
    TimeSeries v = Series("GPS speed", b.gps.t_s, b.gps.speed_m_s);
    v.markers = true;
    d->speed_m_s.push_back(v);
  }
  // Accel x integrated as it is, before the adjustments (the seed's first plot).
  std::vector<double> raw(s.t_s.size(), 0.0);
  for (size_t k = 1; k < s.t_s.size(); ++k) {
    const double a = s.accel_x_m_s2[k - 1];
    raw[k] = raw[k - 1] + (std::isfinite(a) ? a : 0.0) * (s.t_s[k] - s.t_s[k - 1]);
  }
  TimeSeries raw_v = Series("IMU, accel x integrated (no adjustment)", s.t_s, raw);
  raw_v.dashed = true;
  d->speed_m_s.push_back(raw_v);
  d->speed_m_s.push_back(
      Series("IMU, adjusted (bias at stops, zero at stops)", s.t_s, s.speed_accel_m_s));
  d->lateral_m_s2.push_back(Series("ω·V (gyro z × GPS speed)", s.t_s, s.omega_v_m_s2));
  d->lateral_m_s2.push_back(Series("measured a_y", s.t_s, s.accel_y_smooth_m_s2));
  TimeSeries w = WindowedXc(s, 60.0, 0.02);
  if (!w.t_s.empty()) d->x_c_m.push_back(w);
  if (std::isfinite(b.lateral.x_c_m) && !s.t_s.empty())
    d->x_c_m.push_back(Constant("least squares over the drive (baseline)", s.t_s.front(),
                                s.t_s.back(), b.lateral.x_c_m));
  if (b.has_gps) {
    EnuTrack g = Reframe("GPS", b.frame, to, b.gps.t_s, b.gps.east_m, b.gps.north_m);
    g.markers = true;
    d->tracks.push_back(g);
  }
  d->tracks.push_back(
      Reframe("dead reckoning (baseline)", b.frame, to, s.t_s, s.dr_east_m, s.dr_north_m));
}

// The smoother's heading, speed, x_c, track and field residual (the knots whose magnetometer
// factor was left out drawn apart); the outage re-solve's track.
void AddSmoother(const SmootherResult& sm, const OutageResult* outage, ReportData* d) {
  std::vector<double> t, h, v;
  for (const SmootherKnot& k : sm.knots) {
    t.push_back(k.t_s);
    h.push_back(k.heading_rad);
    v.push_back(k.speed_m_s);
  }
  d->heading_deg.push_back(Colored(Series("smoother", t, h, kRadToDeg, true), kSmootherColor));
  d->speed_m_s.push_back(Series("smoother", t, v));
  if (!t.empty())
    d->x_c_m.push_back(Constant("smoother", t.front(), t.back(), sm.calibration.x_c_m));
  d->tracks.push_back(SmootherEnu("smoother", sm));
  TimeSeries along{"along magnetic north", t, {}, "#1f77b4"};
  TimeSeries across{"across (east of magnetic north)", t, {}, "#ff7f0e"};
  TimeSeries left_out{"left out (transient field): magnitude", t, {}, "#9467bd"};
  left_out.markers = true;
  bool any_left_out = false;
  for (const SmootherKnot& k : sm.knots) {
    along.value.push_back(k.mag_used ? k.field_along_gauss : kNaN);
    across.value.push_back(k.mag_used ? k.field_across_gauss : kNaN);
    const bool out = !k.mag_used && std::isfinite(k.field_along_gauss);
    left_out.value.push_back(out ? std::hypot(k.field_along_gauss, k.field_across_gauss) : kNaN);
    any_left_out = any_left_out || out;
  }
  d->field_residual_gauss.push_back(std::move(along));
  d->field_residual_gauss.push_back(std::move(across));
  if (any_left_out) d->field_residual_gauss.push_back(std::move(left_out));
  if (outage && !outage->solution.knots.empty())
    d->tracks.push_back(
        SmootherEnu("smoother, GPS removed in the outage windows", outage->solution));
}

}  // namespace

ReportData MakeReportData(const JobResults& r, const nlohmann::json& flags,
                          double min_course_speed_m_s) {
  ReportData d;
  AddMagnetometer(r, &d);
  AddSpans(r, flags, &d);
  const BaselineCalibration& c = r.baseline_calibration;
  const bool have_calibration = c.have_circles || c.source.rfind("none", 0) != 0;
  if (const BaselineResult* b = r.baseline) {
    AddBaselineHeadings(*b, have_calibration, &d);
    AddBaselineMotion(*b, r.smoother ? r.smoother->frame : b->frame, &d);
  }
  if (r.smoother) AddSmoother(*r.smoother, r.outage, &d);
  if (r.baseline) AddHeadingErrors(*r.baseline, min_course_speed_m_s, &d);
  return d;
}

}  // namespace navfuse
