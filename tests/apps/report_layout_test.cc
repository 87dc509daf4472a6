// The report of a real recording and of the default dataset as a reader first sees it: laid out
// by headless Chromium at 1400 px (and at a narrow 700 px), the headline, the comparison table
// with its best values marked and the heading-error figure within the first 1,500 px, and no
// element wider than the window anywhere, every collapsed block opened.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace navfuse::testing {
namespace {

void ExpectFirstScreen(const std::string& report, const std::string& work) {
  for (const int width : {1400, 700}) {
    std::string log;
    const std::string text = MeasureLayoutWithChromium(report, work, width, &log);
    const nlohmann::json m = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(m.is_discarded()) << "no measurement at " << width << " px:\n"
                                   << log.substr(0, 2000);
    std::cout << width << " px: " << m.dump() << "\n";
    EXPECT_EQ(m["inner_width"].get<int>(), width);
    EXPECT_LE(m["scroll_width"].get<int>(), width) << report;
    EXPECT_TRUE(m["too_wide"].empty()) << width << " px: " << m["too_wide"].dump();
    EXPECT_GE(m["best_cells"].get<int>(), 3);
    if (width != 1400) continue;
    for (const char* id : {"headline", "comparison", "figure-fig-heading-error"}) {
      const double bottom = m["bottom"][id].get<double>();
      EXPECT_GT(bottom, 0) << id << " missing";
      EXPECT_LE(bottom, 1500) << id << " below the first screen";
    }
  }
}

void RunCompare(const std::string& inputs, const std::string& out_dir) {
  std::string out;
  ASSERT_EQ(RunCommand(NavfuseBinary() + " compare " + inputs + " -o " + out_dir + " 2>&1", &out),
            0)
      << out;
}

// The measurement itself finds what it is there to find.
TEST(ReportLayout, MeasurementCatchesWhatIsTooWide) {
  if (!HaveTool("chromium")) GTEST_SKIP() << "chromium not installed (Debian package chromium)";
  TempDir dir;
  const std::string page = dir.File("wide.html");
  std::ofstream(page) << "<!DOCTYPE html><html><body><div id=\"headline\">h</div>"
                         "<div id=\"wide\" style=\"width:3000px\">x</div>"
                         "<details><summary>s</summary><div style=\"overflow-x:auto\">"
                         "<table id=\"inside\" style=\"width:2500px\"><tr><td class=\"best\">1"
                         "</td></tr></table></div></details></body></html>";
  std::string log;
  const nlohmann::json m = nlohmann::json::parse(
      MeasureLayoutWithChromium(page, dir.path().string(), 1000, &log), nullptr, false);
  ASSERT_FALSE(m.is_discarded()) << log.substr(0, 2000);
  EXPECT_GT(m["scroll_width"].get<int>(), 2000);
  const std::string wide = m["too_wide"].dump();
  EXPECT_NE(wide.find("div#wide"), std::string::npos) << wide;
  EXPECT_NE(wide.find("table#inside"), std::string::npos) << wide;  // in a closed block
  EXPECT_NE(wide.find("\"div\""), std::string::npos) << wide;       // its scrolling container
  EXPECT_EQ(m["best_cells"].get<int>(), 1);
  EXPECT_GT(m["bottom"]["headline"].get<double>(), 0);
  EXPECT_EQ(m["bottom"]["comparison"].get<double>(), -1);
}

TEST(ReportLayout, DefaultDatasetFirstScreen) {
  if (!HaveTool("chromium")) GTEST_SKIP() << "chromium not installed (Debian package chromium)";
  TempDir dir;
  RunCompare(SourcePath("datasets/default/drive.log"), dir.File("out"));
  const std::string html = Slurp(dir.File("out/report.html"));
  // The simulated drive's truth sits beside it: the estimates table has its column.
  EXPECT_NE(html.find("<th>truth</th>"), std::string::npos);
  EXPECT_NE(html.find("id=\"headline\""), std::string::npos);
  ExpectFirstScreen(dir.File("out/report.html"), dir.path().string());
}

TEST(ReportLayout, RealRecordingFirstScreen) {
  if (!SharedDatasetsPresent()) GTEST_SKIP() << "../shared/datasets absent";
  if (!HaveTool("chromium")) GTEST_SKIP() << "chromium not installed (Debian package chromium)";
  TempDir dir;
  const std::string d = SharedDataset("nu-s24-freecode23/first_test/");
  RunCompare(d + "town_imu.csv " + d + "town_gps.csv", dir.File("out"));
  const std::string html = Slurp(dir.File("out/report.html"));
  EXPECT_EQ(html.find("<th>truth</th>"), std::string::npos);
  ExpectFirstScreen(dir.File("out/report.html"), dir.path().string());
}

}  // namespace
}  // namespace navfuse::testing
