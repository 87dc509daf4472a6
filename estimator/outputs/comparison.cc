#include "estimator/outputs/comparison.h"

#include <algorithm>
#include <sstream>
#include <utility>
#include <vector>

#include "drivers/format.h"

namespace navfuse {
namespace {

const std::vector<std::pair<std::string, std::string>>& ComparisonColumns() {
  static const std::vector<std::pair<std::string, std::string>> cols = {
      {"raw_mag", "raw mag"},  {"calibrated_mag", "cal. mag"}, {"gyro", "gyro"},
      {"filter", "filter"},    {"vn100_yaw", "VN-100"},        {"dead_reckoning", "DR"},
      {"smoother", "smoother"}};
  return cols;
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

}  // namespace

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

}  // namespace navfuse
