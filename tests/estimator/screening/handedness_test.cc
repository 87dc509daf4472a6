// The GPS track's handedness against the gyro (estimator/screening/handedness.h): a simulated
// drive turns with its gyro, the same drive with its longitudes negated is its mirror image and
// is mended; so are the real recordings, and the one whose longitudes lost their sign.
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
  const GpsHandedness h = CheckGpsHandedness(sim.drive);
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
  const GpsHandedness h = CheckGpsHandedness(d);
  EXPECT_TRUE(h.decided);
  EXPECT_TRUE(h.mirrored);
  EXPECT_LT(h.correlation, -0.5);
  EXPECT_TRUE(MendGpsHandedness(&d).mirrored);
  ASSERT_EQ(d.gps.size(), sim.drive.gps.size());
  for (size_t i = 0; i < d.gps.size(); ++i) EXPECT_EQ(d.gps[i].lon_deg, sim.drive.gps[i].lon_deg);
  EXPECT_FALSE(CheckGpsHandedness(d).mirrored);
}

TEST(Handedness, TooFewTurnsDecideNothing) {
  const SimulatedDrive sim = ShortDrive();
  Drive d = sim.drive;
  d.gps.resize(10);
  for (GpsFix& f : d.gps) f.lon_deg = -f.lon_deg;
  const GpsHandedness h = CheckGpsHandedness(d);
  EXPECT_FALSE(h.decided);
  EXPECT_FALSE(h.mirrored);
  EXPECT_FALSE(MendGpsHandedness(&d).mirrored);
  EXPECT_EQ(d.gps.front().lon_deg, -sim.drive.gps.front().lon_deg);
}

Drive ReadShared(const std::vector<std::string>& files) {
  std::vector<std::string> paths;
  for (const auto& f : files) paths.push_back(testing::SharedDataset(f));
  Drive d;
  const Status st = ReadRecordings(paths, ReadOptions(), &d);
  EXPECT_TRUE(st.ok()) << files[0] << ": " << st.message();
  return d;
}

// Recordings with hemisphere letters or signed longitudes turn with their gyro; each with its
// longitudes negated is found mirrored and mended.
TEST(Handedness, SignedRecordingsTurnWithTheGyro) {
  const std::vector<std::vector<std::string>> drives = {
      {"nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"},
      {"nu-f24-shrirag10/drive.mat"},
      {"nu-f22-rahulkumar/imudriving1.mat", "nu-f22-rahulkumar/gpsdriving1.mat"},
  };
  for (const auto& files : drives) {
    NAVFUSE_REQUIRE_DATASET(files[0]);
    const Drive d = ReadShared(files);
    const GpsHandedness h = CheckGpsHandedness(d);
    EXPECT_TRUE(h.decided) << files[0];
    EXPECT_FALSE(h.mirrored) << files[0] << ": correlation " << h.correlation;
    EXPECT_GT(h.correlation, 0.6) << files[0];
    Drive lost = d;
    for (GpsFix& f : lost.gps) f.lon_deg = -f.lon_deg;
    EXPECT_TRUE(MendGpsHandedness(&lost).mirrored) << files[0];
    ASSERT_EQ(lost.gps.size(), d.gps.size());
    for (size_t i = 0; i < d.gps.size(); ++i) ASSERT_EQ(lost.gps[i].lon_deg, d.gps[i].lon_deg);
  }
}

// makiseyuki's bare matrices lost the longitude's sign: read as they are, the track is the
// mirror image; mended, every fix is west and the track turns with the gyro.
TEST(Handedness, LostLongitudeSignIsMended) {
  const std::vector<std::string> files = {"nu-s19-makiseyuki/testdrive_imu.mat",
                                          "nu-s19-makiseyuki/testdrive_gps.mat"};
  NAVFUSE_REQUIRE_DATASET(files[0]);
  NAVFUSE_REQUIRE_DATASET(files[1]);
  Drive d = ReadShared(files);
  ASSERT_EQ(d.gps.size(), 1270u);
  for (const GpsFix& f : d.gps) ASSERT_GT(f.lon_deg, 0);
  const GpsHandedness h = MendGpsHandedness(&d);
  EXPECT_TRUE(h.decided);
  EXPECT_TRUE(h.mirrored);
  EXPECT_LT(h.correlation, -0.7);
  for (const GpsFix& f : d.gps) ASSERT_LT(f.lon_deg, 0);
  EXPECT_NEAR(d.gps.front().lon_deg, -71.08978817, 1e-7);
  const GpsHandedness after = CheckGpsHandedness(d);
  EXPECT_TRUE(after.decided);
  EXPECT_GT(after.correlation, 0.7);
  EXPECT_FALSE(MendGpsHandedness(&d).mirrored);  // mending again changes nothing
  EXPECT_LT(d.gps.front().lon_deg, 0);
}

}  // namespace
}  // namespace navfuse
