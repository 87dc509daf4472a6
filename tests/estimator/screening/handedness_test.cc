// The GPS track's handedness against the gyro (estimator/screening/handedness.h): a simulated
// drive turns with its gyro, the same drive with its longitudes negated is its mirror image and
// is mended; the real recordings, as read, turn with theirs.
#include "estimator/screening/handedness.h"

#include <gtest/gtest.h>

#include "drivers/recording.h"
#include "estimator/simulation/simulator.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

SimulatedDrive ShortDrive() {
  SimulatorOptions o;
  o.seed = 3;
  o.duration_s = 300;
  return Simulate(o);
}

TEST(Handedness, SimulatedDriveTurnsWithTheGyro) {
  const SimulatedDrive sim = ShortDrive();
  const HandednessResult h = GpsHandedness(sim.drive);
  EXPECT_TRUE(h.decided);
  EXPECT_FALSE(h.mirrored);
  EXPECT_GT(h.correlation, 0.5);
  EXPECT_GE(h.pairs, 20u);
  Drive d = sim.drive;
  EXPECT_FALSE(MendGpsHandedness(&d).mirrored);
  ASSERT_EQ(d.gps.size(), sim.drive.gps.size());
  for (size_t i = 0; i < d.gps.size(); ++i) EXPECT_EQ(d.gps[i].lon_deg, sim.drive.gps[i].lon_deg);
}

TEST(Handedness, NegatedLongitudesAreMirroredAndMended) {
  const SimulatedDrive sim = ShortDrive();
  Drive d = sim.drive;
  for (GpsFix& f : d.gps) f.lon_deg = -f.lon_deg;
  const HandednessResult h = GpsHandedness(d);
  EXPECT_TRUE(h.decided);
  EXPECT_TRUE(h.mirrored);
  EXPECT_LT(h.correlation, -0.5);
  EXPECT_TRUE(MendGpsHandedness(&d).mirrored);
  ASSERT_EQ(d.gps.size(), sim.drive.gps.size());
  for (size_t i = 0; i < d.gps.size(); ++i) EXPECT_EQ(d.gps[i].lon_deg, sim.drive.gps[i].lon_deg);
  EXPECT_FALSE(GpsHandedness(d).mirrored);
}

TEST(Handedness, TooFewTurnsDecideNothing) {
  const SimulatedDrive sim = ShortDrive();
  Drive d = sim.drive;
  d.gps.resize(10);
  for (GpsFix& f : d.gps) f.lon_deg = -f.lon_deg;
  const HandednessResult h = GpsHandedness(d);
  EXPECT_FALSE(h.decided);
  EXPECT_FALSE(h.mirrored);
  EXPECT_FALSE(MendGpsHandedness(&d).mirrored);
  EXPECT_EQ(d.gps.front().lon_deg, -sim.drive.gps.front().lon_deg);
}

// The recordings as the readers give them (makiseyuki's bare matrices lost the longitude's sign,
// which the reader settles): none is left mirrored for the jobs to mend; each with its
// longitudes negated is.
TEST(Handedness, RecordingsAsReadTurnWithTheGyro) {
  const std::vector<std::vector<std::string>> drives = {
      {"nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"},
      {"nu-f24-shrirag10/drive.mat"},
      {"nu-f22-rahulkumar/imudriving1.mat", "nu-f22-rahulkumar/gpsdriving1.mat"},
      {"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"},
  };
  for (const auto& files : drives) {
    NAVFUSE_REQUIRE_DATASET(files[0]);
    std::vector<std::string> paths;
    for (const auto& f : files) paths.push_back(testing::SharedDataset(f));
    Drive d;
    ASSERT_TRUE(ReadRecordings(paths, ReadOptions(), &d).ok()) << files[0];
    const HandednessResult h = GpsHandedness(d);
    EXPECT_TRUE(h.decided) << files[0];
    EXPECT_FALSE(h.mirrored) << files[0] << ": correlation " << h.correlation;
    // The same recording with its longitudes' sign lost is found mirrored and mended.
    Drive lost = d;
    for (GpsFix& f : lost.gps) f.lon_deg = -f.lon_deg;
    EXPECT_TRUE(MendGpsHandedness(&lost).mirrored) << files[0];
    ASSERT_EQ(lost.gps.size(), d.gps.size());
    for (size_t i = 0; i < d.gps.size(); ++i) ASSERT_EQ(lost.gps[i].lon_deg, d.gps[i].lon_deg);
  }
}

}  // namespace
}  // namespace navfuse
