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
main { max-width: 1240px; margin: 0 auto; padding: 12px 24px 40px; background: #fff;
       box-sizing: border-box; overflow-wrap: anywhere; }
h1 { font-size: 1.6em; margin: 0.6em 0 0.1em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ddd; padding-bottom: 3px; margin-top: 1.6em; }
p.subtitle { color: #555; margin-top: 0; font-size: 0.9em; }
div.headline { border-left: 5px solid #2b7a3d; background: #f1f7f2; padding: 6px 16px;
               margin: 0.8em 0; font-size: 1.05em; }
div.headline ul { margin: 0.3em 0; padding-left: 1.1em; }
div.headline li { margin: 0.2em 0; }
nav { font-size: 0.9em; color: #555; }
nav a { margin-right: 1em; white-space: nowrap; }
figure { margin: 1em 0 1.6em; min-width: 0; }
figure svg.plot { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; margin-top: 4px; }
div.figrow { display: flex; flex-wrap: wrap; gap: 16px; }
div.figrow figure { flex: 1 1 480px; margin-top: 0.4em; }
div.table-wrap { max-width: 100%; overflow-x: auto; }
table.data { border-collapse: collapse; margin: 0.8em 0 0.4em; font-size: 0.9em; }
table.data caption { text-align: left; font-weight: bold; padding-bottom: 4px; }
table.data th, table.data td { border: 1px solid #ccc; padding: 3px 8px; vertical-align: top; }
table.data th { background: #f0f0f0; text-align: left; }
table.data td { overflow-wrap: anywhere; }
table.data td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.data td.best { font-weight: bold; background: #dcefdc; }
p.table-note { font-size: 0.85em; color: #555; margin: 0 0 1.2em; }
details { margin: 0.8em 0 1.2em; }
details summary { cursor: pointer; color: #234; }
pre { background: #f5f5f5; padding: 8px; overflow-x: auto; font-size: 0.85em; white-space: pre-wrap; }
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
  const auto key = [&](const std::string& k) { return prefix.empty() ? k : prefix + "." + k; };
  const bool numbers =
      j.is_array() && std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_number(); });
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) Flatten(it.value(), key(it.key()), out);
  } else if (j.is_array() && !numbers && !j.empty()) {
    // Arrays of objects or of arrays by index ("per_window.0.rms_m"), never as raw JSON.
    for (size_t i = 0; i < j.size(); ++i) Flatten(j[i], key(std::to_string(i)), out);
  } else {
    out->push_back({prefix, ValueText(j)});
  }
}

void RenderTable(const ReportTable& t, std::string* h) {
  *h += "<div class=\"table-wrap\"><table class=\"data\"" +
        (t.id.empty() ? std::string() : " id=\"" + Esc(t.id) + "\"") + ">\n";
  if (!t.caption.empty()) *h += "<caption>" + Esc(t.caption) + "</caption>\n";
  if (!t.header.empty()) {
    *h += "<thead><tr>";
    for (const std::string& c : t.header) *h += "<th>" + Esc(c) + "</th>";
    *h += "</tr></thead>\n";
  }
  *h += "<tbody>\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    *h += "<tr>";
    for (size_t c = 0; c < t.rows[r].size(); ++c) {
      const std::string& cell = t.rows[r][c];
      const bool best =
          std::find(t.marked.begin(), t.marked.end(), std::make_pair(r, c)) != t.marked.end();
      // Numbers stay on one line and right-aligned; a long list of them wraps like text.
      std::string cls = LooksNumeric(cell) && cell.size() <= 32 ? "num" : "";
      if (best) cls += cls.empty() ? "best" : " best";
      *h +=
          (cls.empty() ? std::string("<td>") : "<td class=\"" + cls + "\">") + Esc(cell) + "</td>";
    }
    *h += "</tr>\n";
  }
  *h += "</tbody></table></div>\n";
  if (!t.note.empty()) *h += "<p class=\"table-note\">" + Esc(t.note) + "</p>\n";
}

void RenderFigure(const ReportFigure& f, std::string* h) {
  *h += "<figure id=\"figure-" + Esc(f.plot.id) + "\">" + RenderSvg(f.plot);
  if (!f.caption.empty()) *h += "<figcaption>" + Esc(f.caption) + "</figcaption>\n";
  *h += "</figure>\n";
}

void RenderDetails(const ReportDetails& d, std::string* h) {
  *h += "<details" + (d.id.empty() ? std::string() : " id=\"" + Esc(d.id) + "\"") + "><summary>" +
        Esc(d.summary) + "</summary>\n";
  for (const ReportTable& t : d.tables) RenderTable(t, h);
  if (!d.pre.empty()) *h += "<pre>" + Esc(d.pre) + "</pre>\n";
  *h += "</details>\n";
}

void RenderItem(const ReportItem& item, std::string* h) {
  if (const auto* t = std::get_if<ReportText>(&item)) {
    *h += "<p>" + Esc(t->text) + "</p>\n";
  } else if (const auto* p = std::get_if<ReportPre>(&item)) {
    *h += "<pre>" + Esc(p->text) + "</pre>\n";
  } else if (const auto* f = std::get_if<ReportFigure>(&item)) {
    RenderFigure(*f, h);
  } else if (const auto* tb = std::get_if<ReportTable>(&item)) {
    RenderTable(*tb, h);
  } else if (const auto* row = std::get_if<ReportFigureRow>(&item)) {
    *h += "<div class=\"figrow\">\n";
    for (const ReportFigure& fig : row->figures) RenderFigure(fig, h);
    *h += "</div>\n";
  } else if (const auto* d = std::get_if<ReportDetails>(&item)) {
    RenderDetails(*d, h);
  }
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

namespace {

struct EstimateRow {
  std::string name, unit;
  EstimateTerms kind;
};

// The calibration keys in the estimates table's order, and their values.
std::vector<EstimateRow> EstimateRows() {
  std::vector<EstimateRow> rows;
  const char axes[] = {'x', 'y', 'z'};
  for (char a : axes) rows.push_back({std::string("hard iron b_") + a, "gauss", kMagTerms});
  for (char r : axes)
    for (char k : axes) rows.push_back({std::string("soft iron S_") + r + k, "—", kMagTerms});
  rows.push_back({"heading offset D", "deg", kMotionTerms});
  rows.push_back({"gyro z bias", "rad/s", kMotionTerms});
  rows.push_back({"accel x bias", "m/s²", kMotionTerms});
  rows.push_back({"velocity scale s_a", "—", kVehicleTerms});
  rows.push_back({"lever arm x_c", "m", kMotionTerms});
  rows.push_back({"GPS time offset τ", "s", kVehicleTerms});
  rows.push_back({"GPS antenna ahead of the axle", "m", kVehicleTerms});
  return rows;
}
std::vector<double> EstimateValues(const Calibration& c) {
  std::vector<double> v(c.hard_iron_gauss.data(), c.hard_iron_gauss.data() + 3);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) v.push_back(c.soft_iron(r, k));
  for (double x : {c.heading_offset_deg, c.gyro_bias_rad_s, c.accel_bias_m_s2, c.velocity_scale,
                   c.x_c_m, c.gps_time_offset_s, c.gps_antenna_x_m})
    v.push_back(x);
  return v;
}

}  // namespace

ReportTable EstimatesTable(const std::vector<EstimateColumn>& columns, const std::string& id) {
  ReportTable t;
  t.id = id;
  t.caption = "Estimates (± 1σ)";
  t.header = {"quantity"};
  for (const EstimateColumn& c : columns) t.header.push_back(c.name);
  t.header.push_back("unit");
  const std::vector<EstimateRow> rows = EstimateRows();
  std::vector<std::vector<double>> values, sigmas;
  for (const EstimateColumn& c : columns) {
    values.push_back(EstimateValues(*c.value));
    sigmas.push_back(c.sigma ? EstimateValues(*c.sigma) : std::vector<double>(rows.size(), kNaN));
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    std::vector<std::string> row = {rows[i].name};
    for (size_t j = 0; j < columns.size(); ++j) {
      const EstimateColumn& c = columns[j];
      const bool absent = (c.terms & rows[i].kind) == 0;
      row.push_back(absent ? "—" : FormatWithSigma(values[j][i], sigmas[j][i], c.sigma ? 5 : 6));
    }
    row.push_back(rows[i].unit);
    t.rows.push_back(std::move(row));
  }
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
  if (!r.headline.empty()) {
    h += "<div class=\"headline\" id=\"headline\"><ul>\n";
    for (const std::string& line : r.headline) h += "<li>" + Esc(line) + "</li>\n";
    h += "</ul></div>\n";
  }
  if (r.sections.size() > 1) {
    h += "<nav>";
    for (const ReportSection& s : r.sections)
      h += "<a href=\"#" + Esc(s.id) + "\">" + Esc(s.title) + "</a> ";
    if (!r.options.empty()) h += "<a href=\"#options\">Options used</a>";
    h += "</nav>\n";
  }
  for (const ReportSection& s : r.sections) {
    h += "<section id=\"" + Esc(s.id) + "\">\n<h2>" + Esc(s.title) + "</h2>\n";
    for (const ReportItem& item : s.items) RenderItem(item, &h);
    h += "</section>\n";
  }
  if (!r.options.empty()) {
    ReportDetails d;
    d.id = "options-details";
    d.summary = "The options this run used (summary.json options)";
    ReportTable t;
    t.id = "options-table";
    t.header = {"option", "value"};
    for (const auto& [k, v] : FlattenJson(r.options)) t.rows.push_back({k, v});
    d.tables.push_back(std::move(t));
    h += "<section id=\"options\">\n<h2>Options used</h2>\n";
    RenderDetails(d, &h);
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

}  // namespace navfuse
