// The parts of the report's first screen: the headline in words, the best value of each
// comparison row, the flags merged into spans, and how they render.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "estimator/outputs/comparison.h"
#include "estimator/outputs/report.h"
#include "estimator/outputs/report_flags.h"
#include "estimator/outputs/report_headline.h"

namespace navfuse {
namespace {

nlohmann::json Comparison() {
  return nlohmann::json::parse(R"({
    "columns": [{"key": "filter", "label": "filter"}, {"key": "vn100_yaw", "label": "VN-100"},
                {"key": "dead_reckoning", "label": "DR"}, {"key": "smoother", "label": "smoother"}],
    "rows": [
      {"key": "heading_rms_deg", "label": "heading RMS", "best": "smoother",
       "values": {"filter": 3.26, "vn100_yaw": 3.57, "smoother": 2.97}},
      {"key": "outage_rms_m", "label": "outage RMS", "best": "smoother",
       "values": {"dead_reckoning": 33.6, "smoother": 3.75}},
      {"key": "outage_max_m", "label": "outage max", "best": "smoother",
       "values": {"dead_reckoning": 81.4, "smoother": 7.34}},
      {"key": "dr_60_s_m", "label": "DR after 60 s", "best": null,
       "values": {"dead_reckoning": 32.2}}]})");
}

TEST(ReportFirstScreen, ComparisonTableMarksEachRowsBest) {
  const ReportTable t = ComparisonTable(Comparison());
  EXPECT_EQ(t.header, (std::vector<std::string>{"metric", "filter", "VN-100", "DR", "smoother"}));
  EXPECT_EQ(t.marked, (std::vector<std::pair<size_t, size_t>>{{0, 4}, {1, 4}, {2, 4}}));
  EXPECT_EQ(t.note, "Bold: the best value of each row.");
}

TEST(ReportFirstScreen, HeadlineSaysWhichHeadingIsBestAndHowFarTheyDrift) {
  JobResults r;
  const nlohmann::json summary = {
      {"metrics", {{"gps_outage", {{"length_s", 60.0}, {"period_s", 180.0}}}}},
      {"flags", nlohmann::json::array()}};
  const nlohmann::json cmp = Comparison();
  const std::vector<std::string> h = ReportHeadline(r, summary, &cmp);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_NE(h[0].find("No magnetometer calibration"), std::string::npos) << h[0];
  EXPECT_EQ(h[1],
            "Best heading: the smoother, 2.97° RMS against the GPS course with its mean offset "
            "removed (the complementary filter 3.26°, the VN-100's own yaw 3.57°).");
  EXPECT_EQ(h[2],
            "Without GPS for 60 s in every 180 s, the smoother stays within 3.8 m RMS (7.3 m at "
            "worst); dead reckoning drifts 33.6 m RMS (81 m at worst).");
  // Where the GPS altitude check distrusted some removed fixes, the figure over the others.
  nlohmann::json trusted = summary;
  trusted["metrics"]["gps_outage"]["per_window"] = {{{"fixes", 60}}, {{"fixes", 59}}};
  trusted["metrics"]["gps_outage"]["trusted_fixes"] = 100;
  trusted["metrics"]["gps_outage"]["smoother"] = {{"trusted_rms_m", 2.62}};
  EXPECT_EQ(ReportHeadline(r, trusted, &cmp)[2],
            h[2] +
                " Against only the 100 of 119 removed fixes whose altitude a road allows (the "
                "others look like multipath), the smoother's RMS is 2.6 m.");
  trusted["metrics"]["gps_outage"]["trusted_fixes"] = 119;
  EXPECT_EQ(ReportHeadline(r, trusted, &cmp)[2], h[2]);
  // A calibration verdict, where summary.json has one, comes first.
  nlohmann::json with_verdict = summary;
  with_verdict["calibration_verdict"] = {{"grade", "poor"},
                                         {"summary", "poor: the fit residual is 17% of the field"}};
  EXPECT_EQ(ReportHeadline(r, with_verdict, &cmp)[0],
            "Magnetometer calibration on the circles: poor: the fit residual is 17% of the field.");
}

TEST(ReportFirstScreen, FlagsOfOneKindCloseInTimeAreOneSpan) {
  const nlohmann::json flags = nlohmann::json::parse(R"([
    {"kind": "gps_jump", "t_begin_s": 100, "t_end_s": 100, "detail": "a fix 40 m off"},
    {"kind": "mag_disturbance", "t_begin_s": 105, "t_end_s": 110, "detail": "field 0.1 G off"},
    {"kind": "gps_jump", "t_begin_s": 120, "t_end_s": 120, "detail": "a fix 60 m off"},
    {"kind": "gps_jump", "t_begin_s": 400, "t_end_s": 400, "detail": "a fix 20 m off"},
    {"kind": "no_circles", "detail": "no circles"}])");
  const std::vector<FlagSpan> spans = MergeFlags(flags, 30.0);
  ASSERT_EQ(spans.size(), 4u);
  EXPECT_EQ(spans[0].kind, "gps_jump");
  EXPECT_EQ(spans[0].count, 2u);
  EXPECT_EQ(spans[0].t_begin_s, 100);
  EXPECT_EQ(spans[0].t_end_s, 120);
  EXPECT_EQ(spans[0].detail, "a fix 40 m off (and 1 more like it in this span)");
  EXPECT_EQ(spans[2].t_begin_s, 400);
  EXPECT_EQ(FlagsSummary(flags, spans),
            "5 data flags: gps_jump ×3 (in 2 spans), mag_disturbance ×1, no_circles ×1");
  const ReportSection sec = FlagsSection(flags, 90.0);
  ASSERT_EQ(sec.items.size(), 2u);
  const auto* d = std::get_if<ReportDetails>(&sec.items[1]);
  ASSERT_NE(d, nullptr);
  ASSERT_EQ(d->tables.size(), 1u);
  EXPECT_EQ(d->tables[0].rows[0],
            (std::vector<std::string>{"gps_jump", "10.0", "30.0", "2",
                                      "a fix 40 m off (and 1 more like it in this span)"}));
  EXPECT_EQ(d->tables[0].rows[3][1], "");  // no time
}

TEST(ReportFirstScreen, RendersHeadlineMarksRowsOfFiguresAndClosedDetails) {
  Report r;
  r.title = "t";
  r.headline = {"Best heading: the smoother."};
  ReportTable t;
  t.id = "comparison";
  t.header = {"metric", "filter", "smoother"};
  t.rows = {{"heading RMS", "3.26", "2.97"}};
  t.marked = {{0, 2}};
  t.note = "Bold: the best value of each row.";
  ReportFigure a, b;
  a.plot.id = "fig-a";
  b.plot.id = "fig-b";
  ReportDetails d{"metrics-details", "Every number", {t}, ""};
  r.sections = {{"overview", "Overview", {t, ReportFigureRow{{a, b}}, d}}};
  const std::string html = RenderReportHtml(r);
  EXPECT_NE(html.find("<div class=\"headline\" id=\"headline\"><ul>\n<li>Best heading: the "
                      "smoother.</li>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">3.26</td><td class=\"num best\">2.97</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<p class=\"table-note\">Bold: the best value of each row.</p>"),
            std::string::npos);
  EXPECT_NE(html.find("<div class=\"figrow\">\n<figure id=\"figure-fig-a\">"), std::string::npos);
  EXPECT_NE(html.find("<details id=\"metrics-details\"><summary>Every number</summary>"),
            std::string::npos);
  EXPECT_LT(html.find("id=\"headline\""), html.find("id=\"comparison\""));
}

}  // namespace
}  // namespace navfuse
