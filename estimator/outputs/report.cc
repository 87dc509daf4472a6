#include "estimator/outputs/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "drivers/samples.h"

namespace navfuse {
namespace {

const char* kCss = R"css(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #222; background: #fafafa;
       margin: 0; line-height: 1.45; }
main { max-width: 980px; margin: 0 auto; padding: 12px 24px 40px; background: #fff; }
h1 { font-size: 1.6em; margin: 0.6em 0 0.1em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ddd; padding-bottom: 3px; margin-top: 1.6em; }
p.subtitle { color: #555; margin-top: 0; font-size: 0.95em; word-break: break-all; }
nav ul { padding-left: 1.2em; columns: 2; }
figure { margin: 1em 0 1.6em; }
figure svg.plot { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; margin-top: 4px; }
table.data { border-collapse: collapse; margin: 0.8em 0 1.4em; font-size: 0.9em; }
table.data caption { text-align: left; font-weight: bold; padding-bottom: 4px; }
table.data th, table.data td { border: 1px solid #ccc; padding: 3px 8px; }
table.data th { background: #f0f0f0; text-align: left; }
table.data td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
pre { background: #f5f5f5; padding: 8px; overflow-x: auto; font-size: 0.85em; }
footer { color: #777; font-size: 0.85em; margin-top: 2em; }
)css";

std::string Esc(const std::string& s) { return EscapeXml(s); }

bool LooksNumeric(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (!(std::isdigit(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '+' ||
          ch == 'e' || ch == ' ' || ch == ',' || ch == '[' || ch == ']'))
      if (static_cast<unsigned char>(ch) < 0x80) return false;  // "±" (UTF-8) is fine
  return std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '-' || s[0] == '+' ||
         s[0] == '[';
}

std::string NumText(double v) {
  if (!std::isfinite(v)) return "";
  char buf[48];
  if (v == std::round(v) && std::abs(v) < 1e9) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else if (std::abs(v) >= 1000) {
    std::snprintf(buf, sizeof buf, "%.1f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4g", v);
  }
  return buf;
}

std::string ValueText(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_number()) return NumText(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    bool all_num = std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_number(); });
    if (all_num) {
      std::string s = "[";
      for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + NumText(v[i].get<double>());
      return s + "]";
    }
  }
  return v.dump();
}

void Flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out->push_back({prefix, ValueText(j)});
  }
}

void RenderTable(const ReportTable& t, std::string* h) {
  *h += "<table class=\"data\"" + (t.id.empty() ? std::string() : " id=\"" + Esc(t.id) + "\"") +
        ">\n";
  if (!t.caption.empty()) *h += "<caption>" + Esc(t.caption) + "</caption>\n";
  if (!t.header.empty()) {
    *h += "<thead><tr>";
    for (const std::string& c : t.header) *h += "<th>" + Esc(c) + "</th>";
    *h += "</tr></thead>\n";
  }
  *h += "<tbody>\n";
  for (const auto& row : t.rows) {
    *h += "<tr>";
    for (const std::string& c : row)
      *h += (LooksNumeric(c) ? "<td class=\"num\">" : "<td>") + Esc(c) + "</td>";
    *h += "</tr>\n";
  }
  *h += "</tbody></table>\n";
}

// ---- standard figures ---------------------------------------------------------------------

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

}  // namespace

std::vector<std::pair<std::string, std::string>> FlattenJson(const nlohmann::json& j) {
  std::vector<std::pair<std::string, std::string>> out;
  Flatten(j, "", &out);
  return out;
}

std::string FormatWithSigma(double value, double sigma, int digits) {
  if (!std::isfinite(value)) return "—";
  char buf[96];
  if (std::isfinite(sigma) && sigma > 0) {
    int decimals = 1 - static_cast<int>(std::floor(std::log10(sigma)));
    if (decimals > 12) {
      std::snprintf(buf, sizeof buf, "%.4g ± %.2g", value, sigma);
      return buf;
    }
    decimals = std::max(decimals, 0);
    std::snprintf(buf, sizeof buf, "%.*f ± %.*f", decimals, value, decimals, sigma);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  return buf;
}

ReportTable CalibrationTable(const Calibration& e, const Calibration* sigma,
                             const Calibration* truth, const std::string& id) {
  ReportTable t;
  t.id = id;
  t.caption = "Estimates (± 1σ)";
  t.header = {"quantity", "estimate", "unit"};
  if (truth) t.header.insert(t.header.begin() + 2, "truth");
  auto add = [&](const std::string& name, double v, double s, double tv, const std::string& unit) {
    std::vector<std::string> row = {name, FormatWithSigma(v, sigma ? s : kNaN)};
    if (truth) row.push_back(FormatWithSigma(tv, kNaN, 6));
    row.push_back(unit);
    t.rows.push_back(row);
  };
  const Calibration zero;
  const Calibration& s = sigma ? *sigma : zero;
  const Calibration& tr = truth ? *truth : zero;
  const char axes[] = {'x', 'y', 'z'};
  for (int i = 0; i < 3; ++i)
    add(std::string("hard iron b_") + axes[i], e.hard_iron_gauss[i], s.hard_iron_gauss[i],
        tr.hard_iron_gauss[i], "gauss");
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      add(std::string("soft iron S_") + axes[r] + axes[k], e.soft_iron(r, k), s.soft_iron(r, k),
          tr.soft_iron(r, k), "—");
  add("heading offset D", e.heading_offset_deg, s.heading_offset_deg, tr.heading_offset_deg, "deg");
  add("gyro z bias", e.gyro_bias_rad_s, s.gyro_bias_rad_s, tr.gyro_bias_rad_s, "rad/s");
  add("accel x bias", e.accel_bias_m_s2, s.accel_bias_m_s2, tr.accel_bias_m_s2, "m/s²");
  add("velocity scale s_a", e.velocity_scale, s.velocity_scale, tr.velocity_scale, "—");
  add("lever arm x_c", e.x_c_m, s.x_c_m, tr.x_c_m, "m");
  add("GPS time offset τ", e.gps_time_offset_s, s.gps_time_offset_s, tr.gps_time_offset_s, "s");
  add("GPS antenna ahead of the axle", e.gps_antenna_x_m, s.gps_antenna_x_m, tr.gps_antenna_x_m,
      "m");
  return t;
}

ReportTable JsonColumnsTable(const std::string& id, const std::string& caption,
                             const std::vector<std::pair<std::string, nlohmann::json>>& columns) {
  ReportTable t;
  t.id = id;
  t.caption = caption;
  t.header.push_back("metric");
  std::vector<std::string> keys;
  std::vector<std::vector<std::pair<std::string, std::string>>> flat;
  for (const auto& [name, j] : columns) {
    t.header.push_back(name);
    flat.push_back(FlattenJson(j));
    for (const auto& kv : flat.back())
      if (std::find(keys.begin(), keys.end(), kv.first) == keys.end()) keys.push_back(kv.first);
  }
  for (const std::string& k : keys) {
    std::vector<std::string> row = {k};
    for (const auto& f : flat) {
      std::string v;
      for (const auto& kv : f)
        if (kv.first == k) v = kv.second;
      row.push_back(v);
    }
    t.rows.push_back(row);
  }
  return t;
}

std::string RenderReportHtml(const Report& r) {
  std::string h;
  h.reserve(1 << 20);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h +=
      "<title>" + Esc(r.title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n<main>\n";
  h += "<h1>" + Esc(r.title) + "</h1>\n";
  if (!r.subtitle.empty()) h += "<p class=\"subtitle\">" + Esc(r.subtitle) + "</p>\n";
  if (r.sections.size() > 1) {
    h += "<nav><ul>\n";
    for (const ReportSection& s : r.sections)
      h += "<li><a href=\"#" + Esc(s.id) + "\">" + Esc(s.title) + "</a></li>\n";
    if (!r.options.empty()) h += "<li><a href=\"#options\">Options used</a></li>\n";
    h += "</ul></nav>\n";
  }
  for (const ReportSection& s : r.sections) {
    h += "<section id=\"" + Esc(s.id) + "\">\n<h2>" + Esc(s.title) + "</h2>\n";
    for (const ReportItem& item : s.items) {
      if (const auto* t = std::get_if<ReportText>(&item)) {
        h += "<p>" + Esc(t->text) + "</p>\n";
      } else if (const auto* p = std::get_if<ReportPre>(&item)) {
        h += "<pre>" + Esc(p->text) + "</pre>\n";
      } else if (const auto* f = std::get_if<ReportFigure>(&item)) {
        h += "<figure id=\"figure-" + Esc(f->plot.id) + "\">" + RenderSvg(f->plot);
        if (!f->caption.empty()) h += "<figcaption>" + Esc(f->caption) + "</figcaption>\n";
        h += "</figure>\n";
      } else if (const auto* tb = std::get_if<ReportTable>(&item)) {
        RenderTable(*tb, &h);
      }
    }
    h += "</section>\n";
  }
  if (!r.options.empty()) {
    ReportTable t;
    t.id = "options-table";
    t.header = {"option", "value"};
    for (const auto& [k, v] : FlattenJson(r.options)) t.rows.push_back({k, v});
    h += "<section id=\"options\">\n<h2>Options used</h2>\n";
    RenderTable(t, &h);
    h += "</section>\n";
  }
  h += "<footer>" + Esc(r.generator) + "</footer>\n</main>\n</body>\n</html>\n";
  return h;
}

Status WriteReportHtml(const Report& report, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return Status::Error(path + ": cannot open for writing");
  out << RenderReportHtml(report);
  out.close();
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

std::vector<ReportFigure> BuildStandardFigures(const ReportData& d) {
  // One time axis for every time plot.
  double t_lo = d.t0_s, t_hi = kNaN;
  auto see = [&](const std::vector<double>& t) {
    for (double v : t) {
      if (!std::isfinite(v)) continue;
      if (!std::isfinite(d.t0_s) && !(t_lo <= v)) t_lo = v;
      if (!(t_hi >= v)) t_hi = v;
    }
  };
  see(d.mag_t_s);
  for (const auto* group :
       {&d.heading_deg, &d.speed_m_s, &d.lateral_m_s2, &d.x_c_m, &d.field_residual_gauss})
    for (const TimeSeries& s : *group) see(s.t_s);
  for (const EnuTrack& tr : d.tracks) see(tr.t_s);
  TimeAxis ax;
  ax.t0 = std::isfinite(t_lo) ? t_lo : 0;
  const double span = std::isfinite(t_hi) ? t_hi - ax.t0 : 0;
  if (span > 900) {
    ax.scale = 60;
    ax.label = "time since start (min)";
  } else {
    ax.label = "time since start (s)";
  }
  const std::string outage_label = "GPS outage";
  const std::string outage_color = "#9aa7b8";
  const std::string flag_label = "flagged data (see Data flags)";
  const std::string flag_color = "#d62728";

  std::vector<ReportFigure> figs;

  if (!d.mag_raw_x_gauss.empty() && d.mag_raw_x_gauss.size() == d.mag_raw_y_gauss.size()) {
    ReportFigure f;
    f.plot.id = "fig-mag-xy";
    f.plot.title = "Magnetometer x/y before and after calibration";
    f.plot.x_label = "mag x (gauss)";
    f.plot.y_label = "mag y (gauss)";
    f.plot.equal_aspect = true;
    f.plot.height_px = 560;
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
    figs.push_back(std::move(f));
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
    AddWindows(d.flagged, flag_label, flag_color, ax, &f.plot);
    f.caption = "Raw magnetometer x and y; the shaded span is the data the calibration used.";
    figs.push_back(std::move(f));
  }

  auto time_plot = [&](const std::vector<TimeSeries>& group, const std::string& id,
                       const std::string& title, const std::string& ylabel,
                       const std::string& caption, double wrap) {
    if (!HasData(group)) return;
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
    AddWindows(d.gps_outages, outage_label, outage_color, ax, &f.plot);
    AddWindows(d.flagged, flag_label, flag_color, ax, &f.plot);
    f.caption = caption;
    figs.push_back(std::move(f));
  };
  time_plot(d.heading_deg, "fig-heading", "Heading against time", "heading (deg, from true north)",
            "Heading from the raw and calibrated magnetometer, the integrated gyro, the "
            "complementary filter, the smoother and the VN-100's own yaw.",
            360);
  time_plot(d.speed_m_s, "fig-velocity", "Forward velocity", "speed (m/s)",
            "GPS speed against the integrated accelerometer before and after the adjustments.", 0);
  time_plot(d.lateral_m_s2, "fig-lateral", "Lateral acceleration: ω·Ẋ against a_y",
            "acceleration (m/s²)",
            "Yaw rate times forward speed against the measured lateral acceleration.", 0);
  time_plot(d.x_c_m, "fig-xc", "Lever arm x_c", "x_c (m)",
            "IMU position ahead of the centre of rotation.", 0);
  time_plot(d.field_residual_gauss, "fig-field-residual",
            "Magnetometer: the field against the smoothed heading", "field residual (gauss)",
            "The corrected, levelled horizontal field minus the Earth field the smoother's heading "
            "and calibration give, along magnetic north and across it (east of it): the fields "
            "fixed to places along the road, and the transients left out of the solve.",
            0);

  if (!d.tracks.empty()) {
    ReportFigure f;
    f.plot.id = "fig-trajectory";
    f.plot.title = "Trajectories";
    f.plot.x_label = "east (m)";
    f.plot.y_label = "north (m)";
    f.plot.equal_aspect = true;
    f.plot.height_px = 680;
    // The outage stretches of the last track that has times, drawn wide underneath.
    if (!d.gps_outages.empty()) {
      const EnuTrack* ref = nullptr;
      for (const EnuTrack& tr : d.tracks)
        if (tr.t_s.size() == tr.east_m.size() && !tr.t_s.empty()) ref = &tr;
      if (ref) {
        PlotSeries o;
        o.name = outage_label + " (GPS removed)";
        o.color = outage_color;
        o.line_width_px = 10;
        o.opacity = 0.55;
        for (const TimeWindow& w : d.gps_outages) {
          for (size_t i = 0; i < ref->t_s.size(); ++i) {
            if (ref->t_s[i] < w.begin_s || ref->t_s[i] > w.end_s) continue;
            o.x.push_back(ref->east_m[i]);
            o.y.push_back(ref->north_m[i]);
          }
          o.x.push_back(kNaN);
          o.y.push_back(kNaN);
        }
        f.plot.series.push_back(std::move(o));
      }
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
    figs.push_back(std::move(f));
  }
  return figs;
}

}  // namespace navfuse
