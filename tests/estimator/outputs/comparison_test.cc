#include "estimator/outputs/comparison.h"

#include <gtest/gtest.h>

#include <string>

namespace navfuse {
namespace {

// The heading errors of four estimators, the outage drift and the end-to-start errors.
nlohmann::json Metrics() {
  auto e = [](double rms, double offset) {
    return nlohmann::json{{"rms_deg", rms}, {"offset_deg", offset}};
  };
  return {
      {"heading_error_deg",
       {{"raw_mag", e(30.0, -14.0)},
        {"calibrated_mag", e(1.5, 0.1)},
        {"filter", e(2.0, -0.3)},
        {"smoother", e(1.9, 0.8)}}},
      {"gps_outage",
       {{"length_s", 60.0},
        {"period_s", 180.0},
        {"smoother", {{"rms_m", 3.0}, {"max_m", 7.0}, {"percent_of_distance", 1.2}}},
        {"dead_reckoning", {{"rms_m", 30.0}, {"max_m", 80.0}, {"percent_of_distance", 11.0}}}}},
      {"end_to_start_vs_gps",
       {{"gps_end_to_start_m", 21.0}, {"smoother_m", 0.4}, {"baseline_dead_reckoning_m", 300.0}}},
      {"dead_reckoning", {{"accel_speed", {{"error_at_60_s_m", 32.0}}}}}};
}

const nlohmann::json& Row(const nlohmann::json& cmp, const std::string& key) {
  for (const auto& r : cmp["rows"])
    if (r["key"] == key) return r;
  static const nlohmann::json none;
  ADD_FAILURE() << "no row " << key;
  return none;
}

// The text line of a row, found by its label.
std::string Line(const std::string& text, const nlohmann::json& row) {
  const size_t at = text.find(row["label"].get<std::string>());
  EXPECT_NE(at, std::string::npos) << row["label"];
  return at == std::string::npos ? "" : text.substr(at, text.find('\n', at) - at);
}

TEST(Comparison, BestIsTheLowestValueAndForTheOffsetTheSmallestMagnitude) {
  const nlohmann::json cmp = ComparisonJson(Metrics(), true);
  EXPECT_EQ(Row(cmp, "heading_rms_deg")["best"], "calibrated_mag");
  EXPECT_EQ(Row(cmp, "heading_offset_deg")["best"], "calibrated_mag");
  EXPECT_EQ(Row(cmp, "outage_percent")["best"], "smoother");
  EXPECT_EQ(Row(cmp, "end_to_start_vs_gps_m")["best"], "smoother");
  // One number: nothing to be best against.
  EXPECT_TRUE(Row(cmp, "dr_60_s_m")["best"].is_null());
  const std::string text = ComparisonText(cmp);
  EXPECT_NE(Line(text, Row(cmp, "heading_rms_deg")).find("1.50*"), std::string::npos) << text;
  EXPECT_EQ(Line(text, Row(cmp, "heading_rms_deg")).find("1.90*"), std::string::npos) << text;
  EXPECT_EQ(Line(text, Row(cmp, "dr_60_s_m")).find('*'), std::string::npos) << text;
  EXPECT_NE(text.find("* the best of its row"), std::string::npos) << text;
}

TEST(Comparison, SignedOffsetIsMarkedByMagnitudeNotByValue) {
  nlohmann::json m = Metrics();
  m["heading_error_deg"].erase("calibrated_mag");
  const nlohmann::json cmp = ComparisonJson(m, true);
  // raw mag's -14 is the lowest value; filter's -0.3 the smallest offset.
  EXPECT_EQ(Row(cmp, "heading_offset_deg")["best"], "filter");
  EXPECT_EQ(Row(cmp, "heading_rms_deg")["best"], "smoother");
}

TEST(Comparison, RowNamesSayWhatTheyHold) {
  const nlohmann::json cmp = ComparisonJson(Metrics(), true);
  EXPECT_EQ(Row(cmp, "heading_offset_deg")["label"], "  mean offset, estimate - course (deg)");
  EXPECT_EQ(Row(cmp, "heading_rms_deg")["label"],
            "heading RMS vs GPS course, mean offset removed (deg)");
  EXPECT_EQ(Row(cmp, "outage_percent")["label"],
            "GPS outage 60 s/180 s: sum of max / distance (%)");
  EXPECT_EQ(Row(cmp, "outage_percent")["values"]["smoother"], 1.2);
  EXPECT_EQ(Row(cmp, "end_to_start_vs_gps_m")["label"],
            "end-to-start vector vs GPS's, GPS's 21.0 m (m)");
  for (const auto& r : cmp["rows"]) EXPECT_NE(r["key"], "return_to_start_m");
}

TEST(Comparison, WithoutACalibrationTheCalibratedColumnIsADashWithANote) {
  const nlohmann::json cmp = ComparisonJson(Metrics(), false);
  // Its numbers (here the lowest) are neither shown nor marked.
  EXPECT_FALSE(Row(cmp, "heading_rms_deg")["values"].contains("calibrated_mag"));
  EXPECT_EQ(Row(cmp, "heading_rms_deg")["best"], "smoother");
  bool found = false;
  for (const auto& c : cmp["columns"])
    if (c["key"] == "calibrated_mag") {
      found = true;
      EXPECT_EQ(c["available"], false);
    }
  EXPECT_TRUE(found);
  ASSERT_EQ(cmp["notes"].size(), 1u);
  const std::string note = cmp["notes"][0];
  EXPECT_NE(note.find("no magnetometer calibration exists"), std::string::npos);

  const std::string text = ComparisonText(cmp);
  EXPECT_NE(text.find("cal. mag"), std::string::npos) << text;
  EXPECT_NE(text.find(note), std::string::npos) << text;
  for (const auto& r : cmp["rows"])
    EXPECT_NE(Line(text, r).find("\xe2\x80\x94"), std::string::npos) << Line(text, r);
  EXPECT_EQ(text.find("1.50"), std::string::npos) << text;

  const ReportTable t = ComparisonTable(cmp);
  EXPECT_EQ(t.id, "comparison");
  ASSERT_GE(t.header.size(), 3u);
  EXPECT_EQ(t.header[2], "cal. mag");
  for (const auto& row : t.rows) EXPECT_EQ(row[2], "\xe2\x80\x94");
  EXPECT_NE(t.note.find(note), std::string::npos);
}

TEST(Comparison, WithACalibrationTheColumnHoldsItsNumbersAndNoNote) {
  const nlohmann::json cmp = ComparisonJson(Metrics(), true);
  EXPECT_TRUE(cmp["notes"].empty());
  const ReportTable t = ComparisonTable(cmp);
  EXPECT_EQ(t.rows[0][2], "1.50");
}

// The table's columns line up when a cell holds a multi-byte dash.
TEST(Comparison, TextColumnsLineUpWithDashes) {
  const std::string text = ComparisonText(ComparisonJson(Metrics(), false));
  const std::string header = text.substr(0, text.find('\n'));
  const size_t smoother_end = header.find("smoother") + std::string("smoother").size();
  const nlohmann::json cmp = ComparisonJson(Metrics(), false);
  const std::string line = Line(text, Row(cmp, "heading_rms_deg"));
  // Count characters, not bytes, up to the smoother's number.
  size_t chars = 0, at = 0;
  const size_t end = line.find("1.90") + 4;
  for (; at < end; ++at) chars += (line[at] & 0xC0) != 0x80;
  EXPECT_EQ(chars, smoother_end) << header << "\n" << line;
}

}  // namespace
}  // namespace navfuse
