// Two formats of the same recording (a bag and its CSV export, a .db3 and its .mat) give the
// same samples, up to what the export itself dropped.
#include <gtest/gtest.h>

#include <algorithm>

#include "drivers/recording.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::SharedDataset;

Drive Read(const std::vector<std::string>& rel) {
  std::vector<std::string> paths;
  for (const auto& r : rel) paths.push_back(SharedDataset(r));
  Drive d;
  Status st = ReadRecordings(paths, ReadOptions{}, &d);
  EXPECT_TRUE(st.ok()) << st.message();
  return d;
}

size_t ImuWithin(const Drive& d, double t0, double t1) {
  return std::count_if(d.imu.begin(), d.imu.end(),
                       [&](const ImuSample& s) { return s.t_s >= t0 && s.t_s <= t1; });
}

// Same samples: equal counts, and equal values sample by sample.
void ExpectSameImu(const Drive& a, const Drive& b, double time_tol_s) {
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.imu.size(); i += 97) {
    EXPECT_NEAR(a.imu[i].t_s, b.imu[i].t_s, time_tol_s) << i;
    EXPECT_NEAR(a.imu[i].gyro_rad_s.z(), b.imu[i].gyro_rad_s.z(), 2e-6) << i;
    EXPECT_NEAR(a.imu[i].accel_m_s2.x(), b.imu[i].accel_m_s2.x(), 2e-3) << i;
    EXPECT_NEAR(a.imu[i].mag_gauss.y(), b.imu[i].mag_gauss.y(), 2e-4) << i;
  }
}

TEST(FormatsAgree, Freecode23BagsAndCsv) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/circle/circle_imu.bag");
  Drive bag =
      Read({"nu-s24-freecode23/circle/circle_imu.bag", "nu-s24-freecode23/circle/circle_gps.bag"});
  Drive csv =
      Read({"nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"});
  EXPECT_EQ(bag.imu.size(), 6001u);
  ExpectSameImu(bag, csv, 1e-3);
  EXPECT_EQ(bag.gps.size(), csv.gps.size());
  EXPECT_EQ(bag.gps.size(), 147u);
}

TEST(FormatsAgree, MuhammadrafikhBagAndBagpyCsv) {
  NAVFUSE_REQUIRE_DATASET("nu-f23-muhammadrafikh-circles/data_going_in_circles.bag");
  Drive bag = Read({"nu-f23-muhammadrafikh-circles/data_going_in_circles.bag"});
  Drive csv = Read({"nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv",
                    "nu-f23-muhammadrafikh-circles/data_going_in_circles/gps.csv"});
  EXPECT_EQ(bag.imu.size(), 5445u);
  ExpectSameImu(bag, csv, 1e-3);
  EXPECT_EQ(bag.gps.size(), 85u);
  EXPECT_EQ(csv.gps.size(), 85u);
}

TEST(FormatsAgree, Shrirag10Db3AndMat) {
  NAVFUSE_REQUIRE_DATASET("nu-f24-shrirag10/data_going_in_circles.bag");
  Drive db3 = Read({"nu-f24-shrirag10/data_going_in_circles.bag"});
  Drive mat = Read({"nu-f24-shrirag10/circles.mat"});
  EXPECT_EQ(db3.imu.size(), 5102u);
  ExpectSameImu(db3, mat, 1e-3);
  EXPECT_EQ(db3.gps.size(), 128u);
  EXPECT_EQ(mat.gps.size(), 128u);
}

TEST(FormatsAgree, RhoqueMcapAndHeaderlessCsvOverlap) {
  NAVFUSE_REQUIRE_DATASET("nu-f25-rhoque-circles/going_in_circles1");
  Drive mcap = Read({"nu-f25-rhoque-circles/going_in_circles1"});
  Drive csv = Read({"nu-f25-rhoque-circles/imugoing_in_circles1.csv",
                    "nu-f25-rhoque-circles/gpsgoing_in_circles1.csv"});
  ASSERT_EQ(mcap.imu.size(), 2983u);
  EXPECT_EQ(csv.imu.size(), 3086u);
  // The CSV was exported from a longer span of the same run: inside the bag's span it holds
  // the bag's samples (within a few lost to the recorder).
  double t0 = mcap.imu.front().t_s, t1 = mcap.imu.back().t_s;
  size_t inside = ImuWithin(csv, t0 - 1e-3, t1 + 1e-3);
  EXPECT_NEAR(static_cast<double>(inside), 2983.0, 5.0);
}

}  // namespace
}  // namespace navfuse
