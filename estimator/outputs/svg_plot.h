// A small SVG plotting library for the report: line and scatter plots of named series, axes
// with nice ticks, units in the axis titles, a legend, an equal-aspect option (maps,
// magnetometer ellipses), shaded x spans (calibration window, GPS outages) and NaN gaps.
//
// The output is one self-contained <svg> element with presentation attributes only (no CSS, no
// script), so it looks the same inline in report.html and saved on its own. Each plotted series
// is a <g class="series" data-name=".." data-points="N"> (N = points drawn after thinning) and
// the <svg> carries the plot's id, so a browser test can find every figure and its data.
//
// Long series are thinned before drawing: a line keeps the first, lowest, highest and last point
// of each pixel column (the drawn shape is unchanged), a scatter keeps every k-th point.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace navfuse {

enum class SeriesStyle { kLine, kMarkers, kLineAndMarkers };

struct PlotSeries {
  std::string name;          // legend text
  std::vector<double> x, y;  // same length; NaN in either breaks a line
  SeriesStyle style = SeriesStyle::kLine;
  std::string color;              // CSS colour; empty: the next palette colour no series uses
  double line_width_px = 1.5;     // px
  double marker_radius_px = 1.8;  // px
  bool dashed = false;
  double opacity = 1.0;    // 0..1
  double wrap_period = 0;  // > 0 (e.g. 360 for degrees): a jump over half of it breaks the
                           // line instead of drawing a vertical stroke across the plot
};

// A shaded band over [x_begin, x_end] across the full plot height.
struct PlotSpan {
  double x_begin = 0, x_end = 0;
  std::string label;  // legend text; spans with the same label share one entry
  std::string color = "#f2b134";
  double opacity = 0.22;  // 0..1
};

struct Plot {
  std::string id;  // id of the <svg>, e.g. "fig-heading" (unique in the page)
  std::string title;
  std::string x_label, y_label;  // with units: "time since start (s)", "heading (deg)"
  std::vector<PlotSeries> series;
  std::vector<PlotSpan> spans;
  double width_px = 900, height_px = 400;
  bool equal_aspect = false;                                // one data unit is as long on x as on y
  double x_min = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
  size_t max_points = 3000;  // per series before thinning starts
};

std::string RenderSvg(const Plot& plot);

// Tick positions with a step of 1, 2, 2.5 or 5 times a power of ten, about `target` of them,
// all inside [lo, hi].
struct Ticks {
  std::vector<double> values;
  double step = 1;
};
Ticks NiceTicks(double lo, double hi, int target);
// Tick label with just enough decimals for the step ("0.25", "1500", "-2").
std::string FormatTick(double value, double step);

// The palette colour for a series index (Tableau 10).
const char* PaletteColor(size_t index);

// XML/HTML text escaping (&, <, >, ", ').
std::string EscapeXml(const std::string& s);

}  // namespace navfuse
