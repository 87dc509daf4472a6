// The lab's figures from plain series (BuildStandardFigures, declared in report.h): one time axis
// for every time plot, GPS outages and flagged data shaded on each, the maps at equal aspect.
#include <algorithm>
#include <cmath>

#include "drivers/samples.h"
#include "estimator/outputs/report.h"

namespace navfuse {
namespace {

const char* kOutageLabel = "GPS outage";
const char* kOutageColor = "#9aa7b8";
const char* kFlagLabel = "flagged data (see Data flags)";
const char* kFlagColor = "#d62728";

struct TimeAxis {
  double t0 = 0, scale = 1;  // shown = (t - t0) / scale
  std::string label;
  double Map(double t) const { return (t - t0) / scale; }
};

PlotSeries FromTime(const TimeSeries& ts, const TimeAxis& ax) {
  PlotSeries s;
  s.name = ts.name;
  s.color = ts.color;
  s.dashed = ts.dashed;
  s.style = ts.markers ? SeriesStyle::kMarkers : SeriesStyle::kLine;
  const size_t n = std::min(ts.t_s.size(), ts.value.size());
  s.x.reserve(n);
  for (size_t i = 0; i < n; ++i) s.x.push_back(ax.Map(ts.t_s[i]));
  s.y.assign(ts.value.begin(), ts.value.begin() + n);
  return s;
}

void AddWindows(const std::vector<TimeWindow>& w, const std::string& label,
                const std::string& color, const TimeAxis& ax, Plot* p) {
  for (const TimeWindow& win : w) {
    PlotSpan sp;
    sp.x_begin = ax.Map(win.begin_s);
    sp.x_end = ax.Map(win.end_s);
    sp.label = label;
    sp.color = color;
    p->spans.push_back(sp);
  }
}

bool HasData(const std::vector<TimeSeries>& v) {
  for (const TimeSeries& s : v)
    if (!s.t_s.empty() && !s.value.empty()) return true;
  return false;
}

// Seconds from the earliest time given (minutes for drives over a quarter of an hour).
TimeAxis MakeTimeAxis(const ReportData& d) {
  double t_lo = d.t0_s, t_hi = kNaN;
  auto see = [&](const std::vector<double>& t) {
    for (double v : t) {
      if (!std::isfinite(v)) continue;
      if (!std::isfinite(d.t0_s) && !(t_lo <= v)) t_lo = v;
      if (!(t_hi >= v)) t_hi = v;
    }
  };
  see(d.mag_t_s);
  for (const auto* group : {&d.heading_deg, &d.heading_error_deg, &d.speed_m_s, &d.lateral_m_s2,
                            &d.x_c_m, &d.field_residual_gauss})
    for (const TimeSeries& s : *group) see(s.t_s);
  for (const EnuTrack& tr : d.tracks) see(tr.t_s);
  TimeAxis ax;
  ax.t0 = std::isfinite(t_lo) ? t_lo : 0;
  const double span = std::isfinite(t_hi) ? t_hi - ax.t0 : 0;
  ax.scale = span > 900 ? 60 : 1;
  ax.label = span > 900 ? "time since start (min)" : "time since start (s)";
  return ax;
}

// A plot where a unit is as long on x as on y (maps, magnetometer circles).
ReportFigure EqualAspectFigure(const std::string& id, const std::string& title,
                               const std::string& x_label, const std::string& y_label,
                               double height_px) {
  ReportFigure f;
  f.plot.id = id;
  f.plot.title = title;
  f.plot.x_label = x_label;
  f.plot.y_label = y_label;
  f.plot.equal_aspect = true;
  f.plot.height_px = height_px;
  return f;
}

void AddMagnetometerFigures(const ReportData& d, const TimeAxis& ax,
                            std::vector<ReportFigure>* figs) {
  if (!d.mag_raw_x_gauss.empty() && d.mag_raw_x_gauss.size() == d.mag_raw_y_gauss.size()) {
    ReportFigure f =
        EqualAspectFigure("fig-mag-xy", "Magnetometer x/y before and after calibration",
                          "mag x (gauss)", "mag y (gauss)", 560);
    PlotSeries raw{"raw", d.mag_raw_x_gauss, d.mag_raw_y_gauss, SeriesStyle::kMarkers, "#7f7f7f"};
    raw.marker_radius_px = 1.3;
    f.plot.series.push_back(raw);
    if (!d.mag_cal_x_gauss.empty()) {
      PlotSeries cal{"calibrated, levelled", d.mag_cal_x_gauss, d.mag_cal_y_gauss,
                     SeriesStyle::kMarkers, "#d62728"};
      cal.marker_radius_px = 1.3;
      f.plot.series.push_back(cal);
    }
    f.caption =
        "Horizontal magnetometer components. A good calibration turns the off-centre ellipse of "
        "the raw data into a circle centred on the origin.";
    figs->push_back(std::move(f));
  }
  if (!d.mag_t_s.empty() && !d.mag_raw_x_gauss.empty()) {
    ReportFigure f;
    f.plot.id = "fig-mag-time";
    f.plot.title = "Magnetometer x and y against time";
    f.plot.x_label = ax.label;
    f.plot.y_label = "magnetic field (gauss)";
    TimeSeries x{"mag x (raw)", d.mag_t_s, d.mag_raw_x_gauss, "#1f77b4"};
    TimeSeries y{"mag y (raw)", d.mag_t_s, d.mag_raw_y_gauss, "#ff7f0e"};
    f.plot.series.push_back(FromTime(x, ax));
    f.plot.series.push_back(FromTime(y, ax));
    AddWindows(d.calibration_windows, "calibration window", "#f2b134", ax, &f.plot);
    AddWindows(d.flagged, kFlagLabel, kFlagColor, ax, &f.plot);
    f.caption = "Raw magnetometer x and y.";
    if (!d.calibration_windows.empty())
      f.caption += " The yellow span is the data the calibration was fitted on.";
    if (!d.flagged.empty()) f.caption += " Red spans are data that screening flagged.";
    figs->push_back(std::move(f));
  }
}

// A plot of a group of series against time, GPS outages and flagged data shaded.
ReportFigure TimePlot(const ReportData& d, const TimeAxis& ax, const std::vector<TimeSeries>& group,
                      const std::string& id, const std::string& title, const std::string& ylabel,
                      const std::string& caption, double wrap) {
  ReportFigure f;
  f.plot.id = id;
  f.plot.title = title;
  f.plot.x_label = ax.label;
  f.plot.y_label = ylabel;
  for (const TimeSeries& ts : group) {
    PlotSeries s = FromTime(ts, ax);
    s.wrap_period = wrap;
    if (ts.markers) s.marker_radius_px = 2.2;
    f.plot.series.push_back(std::move(s));
  }
  AddWindows(d.gps_outages, kOutageLabel, kOutageColor, ax, &f.plot);
  AddWindows(d.flagged, kFlagLabel, kFlagColor, ax, &f.plot);
  f.caption = caption;
  if (!d.gps_outages.empty()) f.caption += " Grey spans: GPS taken away for the outage test.";
  if (!d.flagged.empty()) f.caption += " Red spans: data that screening flagged.";
  return f;
}

// ±R around zero, R covering 98% of the errors of every series but never less than 5°, so that
// one estimator's rare large errors do not flatten the others.
double ErrorRange(const std::vector<TimeSeries>& group) {
  std::vector<double> a;
  for (const TimeSeries& s : group)
    for (double v : s.value)
      if (std::isfinite(v)) a.push_back(std::abs(v));
  if (a.empty()) return 10;
  const size_t k = std::min(a.size() - 1, static_cast<size_t>(0.98 * a.size()));
  std::nth_element(a.begin(), a.begin() + k, a.end());
  return std::clamp(1.15 * a[k], 5.0, 180.0);
}

ReportFigure HeadingErrorFigure(const ReportData& d, const TimeAxis& ax) {
  ReportFigure f =
      TimePlot(d, ax, d.heading_error_deg, "fig-heading-error", "Heading error against time",
               "heading − GPS course (deg)",
               "Each heading minus the GPS course at the fixes where the car moves fast enough "
               "for the course to mean something, wrapped to ±180°; the axis covers 98% of the "
               "errors.",
               360);
  const double r = ErrorRange(d.heading_error_deg);
  f.plot.y_min = -r;
  f.plot.y_max = r;
  for (PlotSeries& s : f.plot.series) s.wrap_period = 0;  // already in (-180, 180]
  return f;
}

void AddTimeFigures(const ReportData& d, const TimeAxis& ax, std::vector<ReportFigure>* figs) {
  auto add = [&](const std::vector<TimeSeries>& group, const std::string& id,
                 const std::string& title, const std::string& ylabel, const std::string& caption,
                 double wrap) {
    if (HasData(group)) figs->push_back(TimePlot(d, ax, group, id, title, ylabel, caption, wrap));
  };
  add(d.heading_deg, "fig-heading", "Heading against time", "heading (deg, from true north)",
      "The GPS course, the complementary filter, the smoother and the VN-100's own yaw.", 360);
  if (HasData(d.heading_error_deg)) figs->push_back(HeadingErrorFigure(d, ax));
  add(d.heading_sources_deg, "fig-heading-sources", "Heading from each source",
      "heading (deg, from true north)",
      "The lab's sources: heading from the raw and the calibrated magnetometer, the integrated "
      "gyro, and the complementary filter that blends the last two.",
      360);
  add(d.speed_m_s, "fig-velocity", "Forward velocity", "speed (m/s)",
      "GPS speed against the integrated accelerometer before and after the adjustments.", 0);
  add(d.lateral_m_s2, "fig-lateral", "Lateral acceleration: ω·Ẋ against a_y", "acceleration (m/s²)",
      "Yaw rate times forward speed against the measured lateral acceleration.", 0);
  add(d.x_c_m, "fig-xc", "Lever arm x_c", "x_c (m)",
      "IMU position ahead of the centre of rotation.", 0);
  add(d.field_residual_gauss, "fig-field-residual",
      "Magnetometer: the field against the smoothed heading", "field residual (gauss)",
      "The corrected, levelled horizontal field minus the Earth field the smoother's heading and "
      "calibration give, along magnetic north and across it (east of it): the fields fixed to "
      "places along the road, and the transients left out of the solve.",
      0);
}

// The outage stretches of the last track that has times, drawn wide underneath the tracks.
PlotSeries OutageStretches(const ReportData& d) {
  PlotSeries o;
  o.name = std::string(kOutageLabel) + " (GPS removed)";
  o.color = kOutageColor;
  o.line_width_px = 10;
  o.opacity = 0.55;
  const EnuTrack* ref = nullptr;
  for (const EnuTrack& tr : d.tracks)
    if (tr.t_s.size() == tr.east_m.size() && !tr.t_s.empty()) ref = &tr;
  if (!ref) return o;
  for (const TimeWindow& w : d.gps_outages) {
    for (size_t i = 0; i < ref->t_s.size(); ++i) {
      if (ref->t_s[i] < w.begin_s || ref->t_s[i] > w.end_s) continue;
      o.x.push_back(ref->east_m[i]);
      o.y.push_back(ref->north_m[i]);
    }
    o.x.push_back(kNaN);
    o.y.push_back(kNaN);
  }
  return o;
}

ReportFigure TrajectoryFigure(const ReportData& d) {
  ReportFigure f =
      EqualAspectFigure("fig-trajectory", "Trajectories", "east (m)", "north (m)", 680);
  if (!d.gps_outages.empty()) {
    PlotSeries o = OutageStretches(d);
    if (!o.x.empty()) f.plot.series.push_back(std::move(o));
  }
  for (const EnuTrack& tr : d.tracks) {
    PlotSeries s;
    s.name = tr.name;
    s.color = tr.color;
    s.x = tr.east_m;
    s.y = tr.north_m;
    s.style = tr.markers ? SeriesStyle::kMarkers : SeriesStyle::kLine;
    s.marker_radius_px = 2.0;
    f.plot.series.push_back(std::move(s));
  }
  f.caption = "Tracks in the local east/north frame of the first good fix.";
  return f;
}

}  // namespace

std::vector<ReportFigure> BuildStandardFigures(const ReportData& d) {
  const TimeAxis ax = MakeTimeAxis(d);
  std::vector<ReportFigure> figs;
  AddMagnetometerFigures(d, ax, &figs);
  AddTimeFigures(d, ax, &figs);
  if (!d.tracks.empty()) figs.push_back(TrajectoryFigure(d));
  return figs;
}

}  // namespace navfuse
