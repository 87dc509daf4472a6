// report.html: one self-contained page (inline CSS, inline SVG figures, no script, no network)
// built from a generic description: a title, sections of text, figures and tables, and the
// options used. BuildStandardFigures makes the figures of the lab's report from plain series,
// so the commands only have to fill ReportData.
//
// Figure ids (the <svg> id; each plotted series is <g class="series" data-points="N">):
//   fig-mag-xy       magnetometer x/y before and after calibration (equal aspect)
//   fig-mag-time     mag x and y against time, calibration window shaded
//   fig-heading      heading against time (GPS course, filter, smoother, VN-100)
//   fig-heading-error    each heading minus the GPS course at the fixes, wrapped to ±180°
//   fig-heading-sources  raw and calibrated magnetometer, gyro and filter headings
//   fig-velocity     GPS and IMU velocity before and after adjustment
//   fig-lateral      omega * V against measured a_y
//   fig-xc           x_c
//   fig-trajectory   trajectories overlaid (east/north, equal aspect), outages marked
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/outputs/svg_plot.h"

namespace navfuse {

struct ReportText {
  std::string text;  // one paragraph, plain text (escaped when written)
};
struct ReportPre {
  std::string text;  // preformatted (terminal tables, command lines)
};
struct ReportFigure {
  Plot plot;
  std::string caption;
};
struct ReportTable {
  std::string id;
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Cells drawn as the best of their row, {row, column} with column 0 the first cell.
  std::vector<std::pair<size_t, size_t>> marked;
  std::string note;  // a line under the table (e.g. what "—" or the marks mean)
};
// Figures side by side (each at least half the page wide when there is room, else stacked).
struct ReportFigureRow {
  std::vector<ReportFigure> figures;
};
// A block closed until the reader opens it: `summary` is its one visible line.
struct ReportDetails {
  std::string id;
  std::string summary;
  std::vector<ReportTable> tables;
  std::string pre;  // preformatted text after the tables (raw JSON), may be empty
};
using ReportItem =
    std::variant<ReportText, ReportPre, ReportFigure, ReportTable, ReportFigureRow, ReportDetails>;

struct ReportSection {
  std::string id;  // anchor, e.g. "heading"
  std::string title;
  std::vector<ReportItem> items;
};

struct Report {
  std::string title;
  std::string subtitle;  // e.g. the command line and the inputs
  // The answer first, in words: a few sentences shown above everything else (id "headline").
  std::vector<std::string> headline;
  std::vector<ReportSection> sections;
  // The options used, as given (printed as a flattened key/value table at the end).
  nlohmann::json options = nlohmann::json::object();
  std::string generator = "navfuse";  // footer text
};

std::string RenderReportHtml(const Report& report);
Status WriteReportHtml(const Report& report, const std::string& path);

// ---- tables ----------------------------------------------------------------------------------

// "1.2346 ± 0.0012": the value rounded to the sigma's second significant digit; without a
// finite sigma, `digits` significant digits.
std::string FormatWithSigma(double value, double sigma, int digits = 5);
// Which calibration keys an estimator estimates (the others show "—", not a default value).
enum EstimateTerms : unsigned {
  kMagTerms = 1,      // hard and soft iron
  kMotionTerms = 2,   // heading offset, gyro and accel bias, x_c
  kVehicleTerms = 4,  // velocity scale, GPS time offset, antenna arm
  kAllTerms = 7,
};
// One estimator's calibration keys as a column of EstimatesTable.
struct EstimateColumn {
  std::string name;                    // header, e.g. "smoother ± 1σ", "truth"
  const Calibration* value = nullptr;  // not null
  const Calibration* sigma = nullptr;  // null: values without "±" (the truth)
  unsigned terms = kAllTerms;          // EstimateTerms it estimates
};
// A row per calibration key (soft iron entry by entry), a column per estimator, the unit last.
// A sigma field of 0 or NaN shows no "±": a default Calibration has soft_iron = I and
// velocity_scale = 1, so zero those in a sigma you build.
ReportTable EstimatesTable(const std::vector<EstimateColumn>& columns,
                           const std::string& id = "estimates");
// Side by side: one row per flattened key ("heading.rms_deg"), one column per named JSON object
// (e.g. {"filter", metrics}, {"smoother", metrics}); missing values stay empty.
ReportTable JsonColumnsTable(const std::string& id, const std::string& caption,
                             const std::vector<std::pair<std::string, nlohmann::json>>& columns);
// Flattens nested objects to "a.b.c" keys; arrays of numbers stay one value, other arrays go by
// index ("a.0.b").
std::vector<std::pair<std::string, std::string>> FlattenJson(const nlohmann::json& j);

// ---- the lab's figures --------------------------------------------------------------------

// A series against time (Unix seconds, or any common axis; shown relative to ReportData::t0_s).
struct TimeSeries {
  std::string name;
  std::vector<double> t_s, value;
  std::string color;  // optional
  bool dashed = false;
  bool markers = false;  // draw points (e.g. 1 Hz GPS) instead of a line
};
// A track in the local ENU frame.
struct EnuTrack {
  std::string name;
  std::vector<double> t_s, east_m, north_m;
  std::string color;
  bool markers = false;
};
struct TimeWindow {
  double begin_s = 0, end_s = 0;
};

// Everything is optional: a figure is made when its data are present.
struct ReportData {
  double t0_s = std::numeric_limits<double>::quiet_NaN();  // NaN: the earliest time given
  // Magnetometer (gauss), raw and corrected, horizontal components.
  std::vector<double> mag_t_s;
  std::vector<double> mag_raw_x_gauss, mag_raw_y_gauss;
  std::vector<double> mag_cal_x_gauss, mag_cal_y_gauss;  // corrected and levelled
  std::vector<TimeWindow> calibration_windows;           // the circles used for the fit
  std::vector<TimeSeries> heading_deg;                   // GPS course and the estimators, [0, 360)
  std::vector<TimeSeries> heading_error_deg;             // minus the GPS course, in (-180, 180]
  std::vector<TimeSeries> heading_sources_deg;   // the lab's: raw/calibrated mag, gyro, filter
  std::vector<TimeSeries> speed_m_s;             // GPS, IMU raw, IMU adjusted, smoother
  std::vector<TimeSeries> lateral_m_s2;          // omega * V and measured a_y
  std::vector<TimeSeries> x_c_m;                 // x_c estimates (windowed, least squares)
  std::vector<TimeSeries> field_residual_gauss;  // the smoother's magnetometer residual
  std::vector<EnuTrack> tracks;                  // GPS, dead reckoning, smoother
  std::vector<TimeWindow> gps_outages;           // marked on time plots and on the map
  std::vector<TimeWindow> flagged;               // data screening flagged (marked on time plots)
};

std::vector<ReportFigure> BuildStandardFigures(const ReportData& data);

}  // namespace navfuse
