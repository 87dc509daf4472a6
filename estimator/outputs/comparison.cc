#include "estimator/outputs/comparison.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "drivers/format.h"

namespace navfuse {
namespace {

constexpr const char* kUnavailable = "\xe2\x80\x94";  // an em dash
constexpr const char* kCalibratedMag = "calibrated_mag";

const std::vector<std::pair<std::string, std::string>>& ComparisonColumns() {
  static const std::vector<std::pair<std::string, std::string>> cols = {
      {"raw_mag", "raw mag"},  {kCalibratedMag, "cal. mag"}, {"gyro", "gyro"},
      {"filter", "filter"},    {"vn100_yaw", "VN-100"},      {"dead_reckoning", "DR"},
      {"smoother", "smoother"}};
  return cols;
}

// How "best" reads for a row.
enum class Best { kLowest, kSmallestMagnitude };

// Appends {key, label, values, best} to rows when values hold a number.
class RowList {
 public:
  explicit RowList(bool have_mag_calibration) : have_mag_calibration_(have_mag_calibration) {}

  void Add(const std::string& key, const std::string& label, nlohmann::json values,
           Best how = Best::kLowest) {
    if (!have_mag_calibration_ && values.contains(kCalibratedMag)) values.erase(kCalibratedMag);
    bool any = false;
    for (const auto& [k, v] : values.items()) any = any || v.is_number();
    if (!any) return;
    rows_.push_back(
        {{"key", key}, {"label", label}, {"values", values}, {"best", BestKey(values, how)}});
  }
  nlohmann::json rows() const { return rows_; }

 private:
  // The key of the best number, null with fewer than two numbers.
  static nlohmann::json BestKey(const nlohmann::json& values, Best how) {
    std::string best;
    double best_v = 0;
    int numbers = 0;
    for (const auto& [k, v] : values.items()) {
      if (!v.is_number()) continue;
      const double x =
          how == Best::kSmallestMagnitude ? std::abs(v.get<double>()) : v.get<double>();
      if (!std::isfinite(x)) continue;
      ++numbers;
      if (best.empty() || x < best_v) {
        best = k;
        best_v = x;
      }
    }
    return numbers >= 2 ? nlohmann::json(best) : nlohmann::json();
  }

  bool have_mag_calibration_;
  nlohmann::json rows_ = nlohmann::json::array();
};

void AddHeadingRows(const nlohmann::json& metrics, RowList* rows) {
  nlohmann::json rms = nlohmann::json::object(), offset = nlohmann::json::object();
  if (metrics.contains("heading_error_deg"))
    for (const auto& [name, e] : metrics["heading_error_deg"].items()) {
      rms[name] = e.value("rms_deg", nlohmann::json());
      offset[name] = e.value("offset_deg", nlohmann::json());
    }
  rows->Add("heading_rms_deg", "heading RMS vs GPS course, mean offset removed (deg)", rms);
  rows->Add("heading_offset_deg", "  mean offset, estimate - course (deg)", offset,
            Best::kSmallestMagnitude);
  nlohmann::json at_axle = nlohmann::json::object();
  if (metrics.contains("heading_error_at_axle_deg"))
    for (const auto& [name, e] : metrics["heading_error_at_axle_deg"].items())
      at_axle[name] = e.value("rms_deg", nlohmann::json());
  rows->Add("heading_at_axle_rms_deg", "  the same RMS vs the rear axle's course (deg)", at_axle);
}

void AddDriftRows(const nlohmann::json& metrics, RowList* rows) {
  if (metrics.contains("gps_outage")) {
    const auto& o = metrics["gps_outage"];
    const std::string what = "GPS outage " + Printf("%.0f", o.value("length_s", 0.0)) + " s/" +
                             Printf("%.0f", o.value("period_s", 0.0)) + " s: ";
    auto pair = [&](const char* field) {
      return nlohmann::json{{"dead_reckoning", o["dead_reckoning"].value(field, nlohmann::json())},
                            {"smoother", o["smoother"].value(field, nlohmann::json())}};
    };
    rows->Add("outage_rms_m", what + "position RMS (m)", pair("rms_m"));
    rows->Add("outage_trusted_rms_m", "  the same RMS, altitude-checked fixes only (m)",
              pair("trusted_rms_m"));
    rows->Add("outage_max_m", what + "position max (m)", pair("max_m"));
    rows->Add("outage_percent", what + "sum of max / distance (%)", pair("percent_of_distance"));
  }
  if (metrics.contains("end_to_start_vs_gps")) {
    const auto& r = metrics["end_to_start_vs_gps"];
    const nlohmann::json gps = r.value("gps_end_to_start_m", nlohmann::json());
    const std::string own = gps.is_number() ? Printf(", GPS's %.1f m", gps.get<double>()) : "";
    rows->Add("end_to_start_vs_gps_m", "end-to-start vector vs GPS's" + own + " (m)",
              {{"dead_reckoning", r.value("baseline_dead_reckoning_m", nlohmann::json())},
               {"smoother", r.value("smoother_m", nlohmann::json())}});
  }
  if (metrics.contains("dead_reckoning")) {
    const auto& d = metrics["dead_reckoning"]["accel_speed"];
    rows->Add("dr_60_s_m", "dead reckoning vs GPS after 60 s (m)",
              {{"dead_reckoning", d.value("error_at_60_s_m", nlohmann::json())}});
    rows->Add("dr_120_s_m", "dead reckoning vs GPS after 120 s (m)",
              {{"dead_reckoning", d.value("error_at_120_s_m", nlohmann::json())}});
    rows->Add("dr_end_m", "dead reckoning vs GPS at the end (m)",
              {{"dead_reckoning", d.value("error_at_end_m", nlohmann::json())}});
  }
}

std::string Cell(const nlohmann::json& values, const std::string& key) {
  if (!values.contains(key) || !values[key].is_number()) return "";
  return Printf("%.2f", values[key].get<double>());
}

bool Available(const nlohmann::json& column) { return column.value("available", true); }

// Columns that have at least one number, and those marked not available.
std::vector<std::pair<std::string, std::string>> UsedColumns(const nlohmann::json& cmp) {
  std::vector<std::pair<std::string, std::string>> used;
  for (const auto& c : cmp["columns"]) {
    const std::string key = c["key"];
    bool any = !Available(c);
    for (const auto& r : cmp["rows"]) any = any || !Cell(r["values"], key).empty();
    if (any) used.push_back({key, c["label"]});
  }
  return used;
}

bool ColumnAvailable(const nlohmann::json& cmp, const std::string& key) {
  for (const auto& c : cmp["columns"])
    if (c["key"] == key) return Available(c);
  return true;
}

// Characters on screen (UTF-8 continuation bytes take none).
size_t Width(const std::string& s) {
  return static_cast<size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

std::string Pad(const std::string& s, size_t w, bool right) {
  const size_t n = Width(s) < w ? w - Width(s) : 0;
  return right ? std::string(n, ' ') + s : s + std::string(n, ' ');
}

}  // namespace

nlohmann::json ComparisonJson(const nlohmann::json& metrics, bool have_mag_calibration) {
  RowList rows(have_mag_calibration);
  AddHeadingRows(metrics, &rows);
  AddDriftRows(metrics, &rows);
  nlohmann::json cols = nlohmann::json::array();
  for (const auto& [key, label] : ComparisonColumns()) {
    nlohmann::json c = {{"key", key}, {"label", label}};
    if (key == kCalibratedMag) c["available"] = have_mag_calibration;
    cols.push_back(c);
  }
  nlohmann::json notes = nlohmann::json::array();
  if (!have_mag_calibration)
    notes.push_back(
        "cal. mag: no magnetometer calibration exists for this drive (circles not found, no "
        "--calibration); the baseline's calibrated heading would repeat raw mag");
  return {{"columns", cols},
          {"rows", rows.rows()},
          {"notes", notes},
          {"best_note",
           "best: per row, the column with the lowest value (the smallest magnitude for the mean "
           "offset); null where fewer than two columns hold a number"}};
}

std::string ComparisonText(const nlohmann::json& cmp) {
  const auto cols = UsedColumns(cmp);
  size_t label_w = 6;
  for (const auto& r : cmp["rows"]) label_w = std::max(label_w, Width(r["label"]));
  std::ostringstream out;
  out << Pad("", label_w, false);
  for (const auto& c : cols) out << "  " << Pad(c.second, 9, true) << " ";
  out << "\n";
  for (const auto& r : cmp["rows"]) {
    out << Pad(r["label"], label_w, false);
    for (const auto& c : cols) {
      const std::string v = Cell(r["values"], c.first);
      const bool best = r.value("best", nlohmann::json()) == c.first;
      const std::string shown = !ColumnAvailable(cmp, c.first) ? kUnavailable : v.empty() ? "-" : v;
      out << "  " << Pad(shown, 9, true) << (best ? "*" : " ");
    }
    out << "\n";
  }
  out << "* the best of its row: the lowest RMS, error or drift (for the mean offset the "
         "smallest magnitude)\n";
  for (const auto& n : cmp.value("notes", nlohmann::json::array()))
    out << n.get<std::string>() << "\n";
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
    for (size_t j = 0; j < cols.size(); ++j) {
      const std::string& key = cols[j].first;
      row.push_back(ColumnAvailable(cmp, key) ? Cell(r["values"], key) : kUnavailable);
      if (r.contains("best") && r["best"] == key) t.marked.push_back({t.rows.size(), j + 1});
    }
    t.rows.push_back(row);
  }
  if (!t.marked.empty()) t.note = "Bold: the best value of each row.";
  for (const auto& n : cmp.value("notes", nlohmann::json::array()))
    t.note += (t.note.empty() ? "" : " ") + n.get<std::string>();
  return t;
}

}  // namespace navfuse
