#include "estimator/outputs/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/samples.h"

namespace navfuse {
namespace {

constexpr double kFontPx = 12;
constexpr double kCharPx = 6.6;  // average sans-serif glyph width at 12 px, for layout
constexpr double kLegendRowPx = 18;

std::string F1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

struct Range {
  double lo = kNaN, hi = kNaN;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    if (!(lo <= v)) lo = v;
    if (!(hi >= v)) hi = v;
  }
  bool Valid() const { return std::isfinite(lo) && std::isfinite(hi); }
};

// Pads a data range a little and gives an empty or degenerate one some width.
void Finish(Range* r) {
  if (!r->Valid()) {
    r->lo = 0, r->hi = 1;
    return;
  }
  double span = r->hi - r->lo;
  if (span <= 0) {
    const double half = std::max(std::abs(r->lo) * 0.05, 0.5);
    r->lo -= half, r->hi += half;
    return;
  }
  r->lo -= 0.03 * span;
  r->hi += 0.03 * span;
}

struct Pt {
  double x, y;
};

// The drawable runs of a series: split at NaN and (for angles) at wraps.
std::vector<std::vector<Pt>> Runs(const PlotSeries& s) {
  std::vector<std::vector<Pt>> runs;
  std::vector<Pt> cur;
  const size_t n = std::min(s.x.size(), s.y.size());
  for (size_t i = 0; i < n; ++i) {
    const double x = s.x[i], y = s.y[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      if (!cur.empty()) runs.push_back(std::move(cur));
      cur.clear();
      continue;
    }
    if (s.wrap_period > 0 && !cur.empty() && std::abs(y - cur.back().y) > 0.5 * s.wrap_period) {
      runs.push_back(std::move(cur));
      cur.clear();
    }
    cur.push_back({x, y});
  }
  if (!cur.empty()) runs.push_back(std::move(cur));
  return runs;
}

// Keeps first, min, max, last of each pixel column (in index order) when x is sorted.
std::vector<Pt> ThinLine(const std::vector<Pt>& pts, double px_per_x, double x0) {
  bool sorted = true;
  for (size_t i = 1; i < pts.size() && sorted; ++i) sorted = pts[i].x >= pts[i - 1].x;
  if (!sorted) {
    const size_t stride = (pts.size() + 2999) / 3000;
    std::vector<Pt> out;
    for (size_t i = 0; i < pts.size(); i += stride) out.push_back(pts[i]);
    if (out.back().x != pts.back().x || out.back().y != pts.back().y) out.push_back(pts.back());
    return out;
  }
  std::vector<Pt> out;
  size_t i = 0;
  while (i < pts.size()) {
    const long col = std::lround(std::floor((pts[i].x - x0) * px_per_x));
    size_t j = i, imin = i, imax = i;
    while (j < pts.size() && std::lround(std::floor((pts[j].x - x0) * px_per_x)) == col) {
      if (pts[j].y < pts[imin].y) imin = j;
      if (pts[j].y > pts[imax].y) imax = j;
      ++j;
    }
    size_t keep[4] = {i, std::min(imin, imax), std::max(imin, imax), j - 1};
    size_t last = static_cast<size_t>(-1);
    for (size_t k : keep) {
      if (k != last) out.push_back(pts[k]);
      last = k;
    }
    i = j;
  }
  return out;
}

struct Mapper {
  double left, top, w, h;
  double x0, x1, y0, y1;
  double X(double x) const { return left + (x - x0) / (x1 - x0) * w; }
  double Y(double y) const { return top + h - (y - y0) / (y1 - y0) * h; }
};

struct LegendItem {
  std::string label, color;
  bool is_span = false, line = true, markers = false, dashed = false;
  double opacity = 1;
};

}  // namespace

const char* PaletteColor(size_t index) {
  static const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kPalette[index % 10];
}

std::string EscapeXml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

Ticks NiceTicks(double lo, double hi, int target) {
  Ticks t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    t.values.push_back(std::isfinite(lo) ? lo : 0);
    return t;
  }
  target = std::max(target, 2);
  // The candidate 1, 2, 2.5, 5, 10 x 10^k whose interval count is closest to the target.
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (std::abs((hi - lo) / (m * mag) - target) < std::abs((hi - lo) / step - target))
      step = m * mag;
  }
  t.step = step;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step) {
    // Land exactly on multiples of step (no 0.30000000000000004, no -0).
    double q = std::round(v / step) * step;
    if (std::abs(q) < 1e-12 * step) q = 0;
    t.values.push_back(q);
    if (t.values.size() > 50) break;
  }
  return t;
}

std::string FormatTick(double value, double step) {
  int decimals = 0;
  if (step > 0 && std::isfinite(step)) {
    decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    // 2.5 x 10^k needs one more digit than its power.
    const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    if (std::abs(mant - 2.5) < 1e-6 && step < 9) ++decimals;
  }
  if (value == 0) value = 0;
  char buf[48];
  if (std::abs(value) >= 1e7 || (std::abs(value) < 1e-4 && value != 0)) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 8), value);
  }
  return buf;
}

namespace {

// Series without a colour take the palette colours no other series asked for, in order.
std::vector<std::string> SeriesColors(const Plot& plot) {
  std::vector<std::string> colors, taken;
  for (const PlotSeries& s : plot.series)
    if (!s.color.empty()) taken.push_back(s.color);
  size_t next = 0;
  for (const PlotSeries& s : plot.series) {
    if (!s.color.empty()) {
      colors.push_back(s.color);
      continue;
    }
    std::string c = PaletteColor(next);
    for (size_t tries = 0; tries < 10; ++tries) {
      c = PaletteColor(next++);
      if (std::find(taken.begin(), taken.end(), c) == taken.end()) break;
    }
    taken.push_back(c);
    colors.push_back(c);
  }
  return colors;
}

// Legend entries: the named series, then the distinct span labels.
std::vector<LegendItem> LegendItems(const Plot& plot, const std::vector<std::string>& colors) {
  std::vector<LegendItem> legend;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    if (s.name.empty()) continue;
    LegendItem it;
    it.label = s.name;
    it.color = colors[i];
    it.line = s.style != SeriesStyle::kMarkers;
    it.markers = s.style != SeriesStyle::kLine;
    it.dashed = s.dashed;
    it.opacity = s.opacity;
    legend.push_back(it);
  }
  for (const PlotSpan& sp : plot.spans) {
    if (sp.label.empty()) continue;
    bool seen = false;
    for (const LegendItem& it : legend) seen |= it.is_span && it.label == sp.label;
    if (seen) continue;
    LegendItem it;
    it.label = sp.label;
    it.color = sp.color;
    it.is_span = true;
    it.opacity = std::max(sp.opacity, 0.35);
    legend.push_back(it);
  }
  return legend;
}

// Where everything goes: the margins, the legend's entries laid out in rows across the width
// (their height decides the top margin), the plot area and the data-to-pixel mapping.
struct Layout {
  double width = 0, height = 0;
  double left = 72, right = 18, bottom = 48, title_h = 8, top = 0, pw = 0, ph = 0;
  std::vector<std::pair<double, double>> legend_xy;  // each legend entry's x, y, px
  Range xr, yr;
  Mapper m{};
};

void PlaceLegend(const std::vector<LegendItem>& legend, Layout* l) {
  double x = l->left, row = 0;
  for (const LegendItem& it : legend) {
    const double w = 34 + kCharPx * it.label.size() + 14;
    if (x + w > l->width - l->right && x > l->left) {
      x = l->left;
      ++row;
    }
    l->legend_xy.emplace_back(x, l->title_h + row * kLegendRowPx + 10);
    x += w;
  }
  const double legend_h =
      legend.empty() ? 4 : (l->legend_xy.back().second - l->title_h - 10) + kLegendRowPx + 6;
  l->top = l->title_h + legend_h;
  l->pw = std::max(l->width - l->left - l->right, 50.0);
  l->ph = std::max(l->height - l->top - l->bottom, 50.0);
}

// The axes' ranges: the data's (the spans' where there is none), the plot's own limits, and
// with equal_aspect one unit per pixel on both.
void FitRanges(const Plot& plot, Layout* l) {
  Range& xr = l->xr;
  Range& yr = l->yr;
  for (const PlotSeries& s : plot.series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
    }
  }
  if (!xr.Valid()) {
    for (const PlotSpan& sp : plot.spans) xr.Add(sp.x_begin), xr.Add(sp.x_end);
  }
  Finish(&xr);
  Finish(&yr);
  if (std::isfinite(plot.x_min)) xr.lo = plot.x_min;
  if (std::isfinite(plot.x_max)) xr.hi = plot.x_max;
  if (std::isfinite(plot.y_min)) yr.lo = plot.y_min;
  if (std::isfinite(plot.y_max)) yr.hi = plot.y_max;
  if (!(xr.hi > xr.lo)) xr.hi = xr.lo + 1;
  if (!(yr.hi > yr.lo)) yr.hi = yr.lo + 1;
  if (plot.equal_aspect) {
    const double ux = (xr.hi - xr.lo) / l->pw, uy = (yr.hi - yr.lo) / l->ph;
    const double u = std::max(ux, uy);
    const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
    xr.lo = cx - 0.5 * u * l->pw, xr.hi = cx + 0.5 * u * l->pw;
    yr.lo = cy - 0.5 * u * l->ph, yr.hi = cy + 0.5 * u * l->ph;
  }
  l->m = Mapper{l->left, l->top, l->pw, l->ph, xr.lo, xr.hi, yr.lo, yr.hi};
}

Layout LayOut(const Plot& plot, const std::vector<LegendItem>& legend) {
  Layout l;
  l.width = plot.width_px;
  l.height = plot.height_px;
  l.title_h = plot.title.empty() ? 8 : 28;
  PlaceLegend(legend, &l);
  FitRanges(plot, &l);
  return l;
}

// The <svg> element's opening, its title, clip path, background and the plot's title.
void AppendHeader(const Plot& plot, const Layout& l, const std::string& clip, std::string* s) {
  const std::string id = EscapeXml(plot.id);
  *s += "<svg id=\"" + id + "\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
        F1(l.width) + "\" height=\"" + F1(l.height) + "\" viewBox=\"0 0 " + F1(l.width) + " " +
        F1(l.height) + "\" role=\"img\" aria-label=\"" + EscapeXml(plot.title) +
        "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"" + F1(kFontPx) +
        "\">\n";
  *s += "<title>" + EscapeXml(plot.title) + "</title>\n";
  *s += "<defs><clipPath id=\"" + clip + "\"><rect x=\"" + F1(l.left) + "\" y=\"" + F1(l.top) +
        "\" width=\"" + F1(l.pw) + "\" height=\"" + F1(l.ph) + "\"/></clipPath></defs>\n";
  *s += "<rect x=\"0\" y=\"0\" width=\"" + F1(l.width) + "\" height=\"" + F1(l.height) +
        "\" fill=\"#ffffff\"/>\n";
  if (!plot.title.empty()) {
    *s += "<text class=\"plot-title\" x=\"" + F1(l.left) + "\" y=\"19\" font-size=\"14\" " +
          "font-weight=\"bold\" fill=\"#222\">" + EscapeXml(plot.title) + "</text>\n";
  }
}

void AppendLegend(const std::vector<LegendItem>& legend, const Layout& l, std::string* s) {
  *s += "<g class=\"legend\">\n";
  for (size_t i = 0; i < legend.size(); ++i) {
    const LegendItem& it = legend[i];
    const double x = l.legend_xy[i].first, y = l.legend_xy[i].second;
    if (it.is_span) {
      *s += "<rect x=\"" + F1(x) + "\" y=\"" + F1(y - 6) + "\" width=\"26\" height=\"12\" fill=\"" +
            it.color + "\" fill-opacity=\"" + F1(it.opacity) + "\"/>";
    } else {
      if (it.line)
        *s += "<line x1=\"" + F1(x) + "\" y1=\"" + F1(y) + "\" x2=\"" + F1(x + 26) + "\" y2=\"" +
              F1(y) + "\" stroke=\"" + it.color + "\" stroke-width=\"2.5\"" +
              (it.dashed ? " stroke-dasharray=\"6 3\"" : "") + "/>";
      if (it.markers)
        *s += "<circle cx=\"" + F1(x + 13) + "\" cy=\"" + F1(y) + "\" r=\"3\" fill=\"" + it.color +
              "\"/>";
    }
    *s += "<text x=\"" + F1(x + 32) + "\" y=\"" + F1(y + 4) + "\" fill=\"#222\">" +
          EscapeXml(it.label) + "</text>\n";
  }
  *s += "</g>\n";
}

void AppendGrid(const Layout& l, const Ticks& xt, const Ticks& yt, std::string* s) {
  *s += "<g class=\"grid\" stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  for (double v : xt.values)
    *s += "<line x1=\"" + F1(l.m.X(v)) + "\" y1=\"" + F1(l.top) + "\" x2=\"" + F1(l.m.X(v)) +
          "\" y2=\"" + F1(l.top + l.ph) + "\"/>";
  for (double v : yt.values)
    *s += "<line x1=\"" + F1(l.left) + "\" y1=\"" + F1(l.m.Y(v)) + "\" x2=\"" + F1(l.left + l.pw) +
          "\" y2=\"" + F1(l.m.Y(v)) + "\"/>";
  *s += "\n</g>\n";
}

void AppendSpans(const Plot& plot, const Layout& l, const std::string& clip, std::string* s) {
  *s += "<g class=\"spans\" clip-path=\"url(#" + clip + ")\">\n";
  for (const PlotSpan& sp : plot.spans) {
    if (!std::isfinite(sp.x_begin) || !std::isfinite(sp.x_end)) continue;
    const double a = l.m.X(std::min(sp.x_begin, sp.x_end));
    const double b = l.m.X(std::max(sp.x_begin, sp.x_end));
    *s += "<rect class=\"span\" data-label=\"" + EscapeXml(sp.label) + "\" x=\"" + F1(a) +
          "\" y=\"" + F1(l.top) + "\" width=\"" + F1(std::max(b - a, 1.0)) + "\" height=\"" +
          F1(l.ph) + "\" fill=\"" + sp.color + "\" fill-opacity=\"" + F1(sp.opacity) + "\"/>\n";
  }
  *s += "</g>\n";
}

// One series: its line as one path (thinned to the pixels past max_points), its markers as
// another (every stride-th point past max_points).
void AppendSeries(const Plot& plot, const PlotSeries& ser, const std::string& color,
                  const Layout& l, const std::string& clip, std::string* s) {
  const double px_per_x = l.pw / (l.xr.hi - l.xr.lo);
  auto runs = Runs(ser);
  size_t total = 0;
  for (const auto& r : runs) total += r.size();
  const bool thin = total > plot.max_points;
  std::string path, dots;
  size_t drawn = 0;
  if (ser.style != SeriesStyle::kMarkers) {
    for (const auto& r : runs) {
      const std::vector<Pt> pts = thin ? ThinLine(r, px_per_x, l.xr.lo) : r;
      for (size_t k = 0; k < pts.size(); ++k) {
        path += (k == 0 ? "M" : "L") + F1(l.m.X(pts[k].x)) + " " + F1(l.m.Y(pts[k].y));
      }
      if (pts.size() == 1) path += "h0.01";  // a lone point stays visible with round caps
      drawn += pts.size();
    }
  }
  if (ser.style != SeriesStyle::kLine) {
    const size_t stride = thin ? (total + plot.max_points - 1) / plot.max_points : 1;
    size_t idx = 0, marks = 0;
    for (const auto& r : runs)
      for (const Pt& p : r) {
        if (idx++ % stride) continue;
        dots += "M" + F1(l.m.X(p.x)) + " " + F1(l.m.Y(p.y)) + "h0";
        ++marks;
      }
    if (ser.style == SeriesStyle::kMarkers) drawn = marks;
  }
  *s += "<g class=\"series\" data-name=\"" + EscapeXml(ser.name) + "\" data-points=\"" +
        std::to_string(drawn) + "\" data-source-points=\"" + std::to_string(total) +
        "\" clip-path=\"url(#" + clip + ")\" opacity=\"" + F1(ser.opacity) + "\">\n";
  if (!path.empty())
    *s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"" +
          F1(ser.line_width_px) + "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"" +
          (ser.dashed ? " stroke-dasharray=\"6 3\"" : "") + "/>\n";
  if (!dots.empty())
    *s += "<path d=\"" + dots + "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"" +
          F1(2 * ser.marker_radius_px) + "\" stroke-linecap=\"round\"/>\n";
  *s += "</g>\n";
}

// The axes: frame, ticks, tick labels and the axis titles; then the <svg>'s end.
void AppendAxes(const Plot& plot, const Layout& l, const Ticks& xt, const Ticks& yt,
                std::string* s) {
  const double left = l.left, top = l.top, pw = l.pw, ph = l.ph;
  *s += "<g class=\"axes\" fill=\"#333\">\n";
  *s += "<rect x=\"" + F1(left) + "\" y=\"" + F1(top) + "\" width=\"" + F1(pw) + "\" height=\"" +
        F1(ph) + "\" fill=\"none\" stroke=\"#888\" stroke-width=\"1\"/>\n";
  for (double v : xt.values) {
    const double x = l.m.X(v);
    *s += "<line x1=\"" + F1(x) + "\" y1=\"" + F1(top + ph) + "\" x2=\"" + F1(x) + "\" y2=\"" +
          F1(top + ph + 5) + "\" stroke=\"#888\"/>";
    *s += "<text x=\"" + F1(x) + "\" y=\"" + F1(top + ph + 18) + "\" text-anchor=\"middle\">" +
          FormatTick(v, xt.step) + "</text>\n";
  }
  for (double v : yt.values) {
    const double y = l.m.Y(v);
    *s += "<line x1=\"" + F1(left - 5) + "\" y1=\"" + F1(y) + "\" x2=\"" + F1(left) + "\" y2=\"" +
          F1(y) + "\" stroke=\"#888\"/>";
    *s += "<text x=\"" + F1(left - 8) + "\" y=\"" + F1(y + 4) + "\" text-anchor=\"end\">" +
          FormatTick(v, yt.step) + "</text>\n";
  }
  *s += "<text class=\"axis-title\" x=\"" + F1(left + pw / 2) + "\" y=\"" + F1(l.height - 10) +
        "\" text-anchor=\"middle\">" + EscapeXml(plot.x_label) + "</text>\n";
  const double ymid = top + ph / 2;
  *s += "<text class=\"axis-title\" x=\"16\" y=\"" + F1(ymid) + "\" text-anchor=\"middle\" " +
        "transform=\"rotate(-90 16 " + F1(ymid) + ")\">" + EscapeXml(plot.y_label) + "</text>\n";
  *s += "</g>\n</svg>\n";
}

}  // namespace

std::string RenderSvg(const Plot& plot) {
  const std::vector<std::string> colors = SeriesColors(plot);
  const std::vector<LegendItem> legend = LegendItems(plot, colors);
  const Layout l = LayOut(plot, legend);
  const std::string clip = EscapeXml(plot.id) + "-clip";
  const Ticks xt = NiceTicks(l.xr.lo, l.xr.hi, std::max(3, static_cast<int>(l.pw / 90)));
  const Ticks yt = NiceTicks(l.yr.lo, l.yr.hi, std::max(3, static_cast<int>(l.ph / 55)));
  std::string s;
  s.reserve(64 * 1024);
  AppendHeader(plot, l, clip, &s);
  AppendLegend(legend, l, &s);
  AppendGrid(l, xt, yt, &s);
  AppendSpans(plot, l, clip, &s);
  for (size_t i = 0; i < plot.series.size(); ++i)
    AppendSeries(plot, plot.series[i], colors[i], l, clip, &s);
  AppendAxes(plot, l, xt, yt, &s);
  return s;
}

}  // namespace navfuse
