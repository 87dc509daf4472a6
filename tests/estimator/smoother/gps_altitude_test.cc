// GpsAltitudeSuspects (gps_altitude.h): fixes at altitudes no road allows.
//
// clang-format off
// | drive (1 Hz fixes, 0.3 m altitude noise) | suspects |
// |---|---|
// | flat, 10 m/s for 10 min | none |
// | a 10% hill climbed and driven down again | none |
// | 2 m/s, 30 s of it 30 m high (multipath under buildings) | exactly those 30 |
// | one fix 12 m high | that fix |
// | the second half 80 m higher (a step no skip bridges) | none |
// | fixes without an altitude, check switched off | none |
// | the recordings: makiseyuki, freecode23, shrirag10, rahulkumar | makiseyuki 3-8%, in 683-722 s among others; the others under 0.5% |
// clang-format on
#include "estimator/smoother/gps_altitude.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "drivers/recording.h"
#include "estimator/common/local_frame.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

// Fixes at 1 Hz driving north at speed_m_s; altitude alt(t, path) plus 0.3 m white noise.
template <typename Alt>
std::vector<GpsFix> FixesAlong(double seconds, double speed_m_s, Alt alt) {
  const LocalFrame frame(42.34, -71.09, 0.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<GpsFix> gps;
  for (double t = 0; t < seconds; t += 1.0) {
    GpsFix f;
    f.t_s = 1.7e9 + t;
    const double path = speed_m_s * t;
    const Eigen::Vector3d g = frame.ToGeodetic(Eigen::Vector3d(0.0, path, 0.0));
    f.lat_deg = g.x();
    f.lon_deg = g.y();
    f.alt_m = alt(t, path) + noise(rng);
    gps.push_back(f);
  }
  return gps;
}

size_t Count(const std::vector<bool>& v) {
  size_t n = 0;
  for (bool b : v) n += b;
  return n;
}

TEST(GpsAltitude, AFlatDriveAndAHillHaveNoSuspect) {
  EXPECT_EQ(Count(GpsAltitudeSuspects(FixesAlong(600, 10, [](double, double) { return 10.0; }),
                                      GpsAltitudeOptions())),
            0u);
  // Up 10% for 300 m, down again: 30 m of climb at the grade a road allows.
  auto hill = [](double, double s) { return s < 300 ? 0.1 * s : std::max(0.0, 60 - 0.1 * s); };
  EXPECT_EQ(Count(GpsAltitudeSuspects(FixesAlong(120, 5, hill), GpsAltitudeOptions())), 0u);
}

TEST(GpsAltitude, ThirtySecondsThirtyMetresHighAtWalkingPaceAreTheSuspects) {
  auto multipath = [](double t, double) { return t >= 200 && t < 230 ? 40.0 : 10.0; };
  const std::vector<GpsFix> gps = FixesAlong(500, 2, multipath);
  const std::vector<bool> s = GpsAltitudeSuspects(gps, GpsAltitudeOptions());
  for (size_t i = 0; i < gps.size(); ++i) EXPECT_EQ(s[i], i >= 200 && i < 230) << i;
  const std::string note = GpsAltitudeNote(gps, s, GpsAltitudeOptions(), gps[0].t_s);
  EXPECT_NE(note.find("30 fixes"), std::string::npos) << note;
  EXPECT_NE(note.find("200-229 s"), std::string::npos) << note;
  EXPECT_EQ(GpsAltitudeNote(gps, std::vector<bool>(gps.size(), false), GpsAltitudeOptions(), 0.0),
            "");
}

TEST(GpsAltitude, OneFixTwelveMetresHighIsTheSuspect) {
  const std::vector<GpsFix> gps =
      FixesAlong(300, 8, [](double t, double) { return t == 150 ? 22.0 : 10.0; });
  const std::vector<bool> s = GpsAltitudeSuspects(gps, GpsAltitudeOptions());
  EXPECT_EQ(Count(s), 1u);
  EXPECT_TRUE(s[150]);
  const std::string note = GpsAltitudeNote(gps, s, GpsAltitudeOptions(), gps[0].t_s);
  EXPECT_EQ(note.rfind("GPS: 1 fix at altitudes no road allows (150 s; up to 12 m", 0), 0u) << note;
}

// A step that stays (a receiver's datum changing) larger than any skip within the horizon
// bridges (at 2 m/s: 15% of 240 m + 3 m + 6 m = 45 m): neither side can be told for the road,
// each is checked on its own, and neither is suspect.
TEST(GpsAltitude, AStepNoSkipBridgesIsNotJudged) {
  const std::vector<bool> s = GpsAltitudeSuspects(
      FixesAlong(600, 2, [](double t, double) { return t < 300 ? 10.0 : 90.0; }),
      GpsAltitudeOptions());
  EXPECT_EQ(Count(s), 0u);
}

TEST(GpsAltitude, FixesWithoutAltitudeOrTheCheckOffAreTrusted) {
  auto multipath = [](double t, double) { return t >= 200 && t < 230 ? 40.0 : 10.0; };
  std::vector<GpsFix> gps = FixesAlong(500, 2, multipath);
  GpsAltitudeOptions off;
  off.check = false;
  EXPECT_EQ(Count(GpsAltitudeSuspects(gps, off)), 0u);
  for (GpsFix& f : gps) f.alt_m = kNaN;
  EXPECT_EQ(Count(GpsAltitudeSuspects(gps, GpsAltitudeOptions())), 0u);
  EXPECT_TRUE(GpsAltitudeSuspects({}, GpsAltitudeOptions()).empty());
}

TEST(GpsAltitude, OnlyMakiseyukisRecordingHasManySuspects) {
  struct Case {
    std::vector<std::string> files;
    double min_fraction, max_fraction;
  };
  const std::vector<Case> cases = {
      {{"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"}, 0.03, 0.08},
      {{"nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"},
       0.0,
       0.005},
      {{"nu-f24-shrirag10/drive.mat"}, 0.0, 0.005},
      {{"nu-f22-rahulkumar/imudriving1.mat", "nu-f22-rahulkumar/gpsdriving1.mat"}, 0.0, 0.005},
  };
  for (const Case& c : cases) {
    NAVFUSE_REQUIRE_DATASET(c.files[0]);
    std::vector<std::string> paths;
    for (const std::string& f : c.files) paths.push_back(testing::SharedDataset(f));
    Drive d;
    ASSERT_TRUE(ReadRecordings(paths, ReadOptions(), &d).ok()) << c.files[0];
    const std::vector<bool> s = GpsAltitudeSuspects(d.gps, GpsAltitudeOptions());
    const double fraction = static_cast<double>(Count(s)) / d.gps.size();
    std::printf("%s: %zu of %zu fixes suspect; %s\n", c.files[0].c_str(), Count(s), d.gps.size(),
                GpsAltitudeNote(d.gps, s, GpsAltitudeOptions(), d.imu.front().t_s).c_str());
    EXPECT_GE(fraction, c.min_fraction) << c.files[0];
    EXPECT_LE(fraction, c.max_fraction) << c.files[0];
    if (c.min_fraction == 0) continue;
    // The 30-60 m excursion while the car crawls at 1-3 m/s: 683-722 s.
    for (size_t i = 0; i < d.gps.size(); ++i) {
      const double t = d.gps[i].t_s - d.imu.front().t_s;
      if (t > 690 && t < 720) EXPECT_TRUE(s[i]) << t;
    }
  }
}

}  // namespace
}  // namespace navfuse
