#include <gtest/gtest.h>

#include <cmath>

#include "estimator/smoother/smoother.h"

namespace navfuse {
namespace {

OutageWindow Window(double distance_m, double max_m, double dr_max_m, size_t fixes) {
  OutageWindow w;
  w.fixes = w.dr_fixes = fixes;
  w.distance_m = distance_m;
  w.rms_m = 0.5 * max_m;
  w.max_m = max_m;
  w.percent_of_distance = 100 * max_m / distance_m;
  w.dr_rms_m = 0.5 * dr_max_m;
  w.dr_max_m = dr_max_m;
  w.dr_percent_of_distance = 100 * dr_max_m / distance_m;
  return w;
}

// A window with 4 m of travel scores 47% on its own; over the windows it weighs by its
// distance: (10 + 1.88) / (1000 + 4), not the mean of 1% and 47%.
TEST(OutageTotals, PercentIsTotalDriftOverTotalDistanceSoAShortWindowDoesNotDominate) {
  OutageResult r;
  r.windows = {Window(1000, 10, 100, 60), Window(4, 1.88, 3, 60)};
  SumOutageWindows(&r);
  EXPECT_NEAR(r.windows[1].percent_of_distance, 47.0, 1e-9);
  EXPECT_NEAR(r.percent_of_distance, 100 * 11.88 / 1004, 1e-9);
  EXPECT_LT(r.percent_of_distance, 2.0);
  EXPECT_NEAR(r.dr_percent_of_distance, 100 * 103.0 / 1004, 1e-9);
  EXPECT_NEAR(r.max_m, 10, 1e-12);
  EXPECT_NEAR(r.dr_max_m, 100, 1e-12);
  // RMS over every fix: both windows have 60.
  EXPECT_NEAR(r.rms_m, std::sqrt((25.0 + 0.94 * 0.94) / 2), 1e-9);
}

TEST(OutageTotals, DeadReckoningOnlyOverTheWindowsItCovers) {
  OutageResult r;
  r.windows = {Window(1000, 10, 100, 60), Window(500, 5, 0, 60)};
  r.windows[1].dr_fixes = 0;
  r.windows[1].dr_rms_m = r.windows[1].dr_max_m = kNaN;
  SumOutageWindows(&r);
  EXPECT_NEAR(r.percent_of_distance, 100 * 15.0 / 1500, 1e-9);
  EXPECT_NEAR(r.dr_percent_of_distance, 100 * 100.0 / 1000, 1e-9);
  EXPECT_NEAR(r.dr_rms_m, 50, 1e-9);

  OutageResult none;
  SumOutageWindows(&none);
  EXPECT_TRUE(std::isnan(none.percent_of_distance));
  EXPECT_TRUE(std::isnan(none.rms_m));
}

// rms_m's standard error from the windows' spread: windows of rms 1, 2, 3 m (sd 1 m) give
// 1 / sqrt(3); one window gives none.
TEST(OutageTotals, RmsSigmaIsTheWindowsStandardError) {
  OutageResult r;
  r.windows = {Window(1000, 2, 10, 60), Window(1000, 4, 10, 60), Window(1000, 6, 10, 60)};
  SumOutageWindows(&r);
  EXPECT_NEAR(r.rms_sigma_m, 1.0 / std::sqrt(3.0), 1e-9);
  OutageResult one;
  one.windows = {Window(1000, 2, 10, 60)};
  SumOutageWindows(&one);
  EXPECT_TRUE(std::isnan(one.rms_sigma_m));
}

}  // namespace
}  // namespace navfuse
