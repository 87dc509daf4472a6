#include "estimator/outputs/map_tracks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace navfuse {
namespace {

// 40 Hz points for duration_s along a line, from a Unix time.
Track FortyHertzTrack(double duration_s) {
  Track t{"smoother", {}};
  for (int k = 0; k * 0.025 < duration_s; ++k)
    t.points.push_back({1711303183.0 + k * 0.025, 42.3371 + 1e-6 * k, -71.0894 - 1e-6 * k});
  return t;
}

TEST(DecimatedTrackTest, FiveHertzOfExactPointsWithBothEnds) {
  const Track t = FortyHertzTrack(60);
  const Track d = DecimatedTrack(t, kTrackIntervalS);
  EXPECT_EQ(d.name, t.name);
  ASSERT_EQ(d.points.size(), 60 * 5 + 1u);
  for (size_t i = 0; i + 1 < d.points.size(); ++i) {
    EXPECT_EQ(d.points[i].time_s, t.points[8 * i].time_s) << i;
    EXPECT_EQ(d.points[i].lat_deg, t.points[8 * i].lat_deg) << i;
  }
  EXPECT_EQ(d.points.back().time_s, t.points.back().time_s);
  EXPECT_EQ(DecimatedTrack(t, 0).points.size(), t.points.size());
}

TEST(DecimatedTrackTest, GapsStayWhereTheyWere) {
  Track t = FortyHertzTrack(30);
  // 5 s without a position from 10 s on.
  for (size_t k = 400; k < 600; ++k) t.points[k].lat_deg = std::numeric_limits<double>::quiet_NaN();
  const Track d = DecimatedTrack(t, kTrackIntervalS);
  // Each side of the gap keeps its own first and last point.
  size_t runs = 0, gap_points = 0;
  bool in_run = false;
  for (size_t i = 0; i < d.points.size(); ++i) {
    const bool valid = std::isfinite(d.points[i].lat_deg);
    if (valid && !in_run) ++runs;
    if (!valid) ++gap_points;
    in_run = valid;
  }
  EXPECT_EQ(runs, 2u);
  EXPECT_EQ(gap_points, 1u);
  auto has_time = [&](double time_s) {
    for (const TrackPoint& p : d.points)
      if (p.time_s == time_s && std::isfinite(p.lat_deg)) return true;
    return false;
  };
  EXPECT_TRUE(has_time(t.points[0].time_s));
  EXPECT_TRUE(has_time(t.points[399].time_s));
  EXPECT_TRUE(has_time(t.points[600].time_s));
  EXPECT_TRUE(has_time(t.points.back().time_s));
  EXPECT_LT(d.points.size(), t.points.size() / 4);
}

}  // namespace
}  // namespace navfuse
