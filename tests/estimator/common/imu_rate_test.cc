#include "estimator/common/imu_rate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace navfuse {
namespace {

std::vector<ImuSample> Stamps(double rate_hz, int n) {
  std::vector<ImuSample> imu(n);
  for (int k = 0; k < n; ++k) imu[k].t_s = 1.7e9 + k / rate_hz + (k % 3 == 0 ? 0.1 / rate_hz : 0);
  return imu;
}

TEST(ImuRate, FortyHertzIsNotLowAndOneHertzIs) {
  const ImuRate fast = MeasureImuRate(Stamps(40, 400));
  EXPECT_NEAR(fast.hz, 40, 0.5);
  EXPECT_FALSE(fast.low);
  EXPECT_TRUE(ImuRateNote(fast).empty());
  EXPECT_FALSE(MeasureImuRate(Stamps(10, 400)).low);
  const ImuRate slow = MeasureImuRate(Stamps(1, 400));
  EXPECT_NEAR(slow.hz, 1, 0.02);
  EXPECT_NEAR(slow.median_interval_s, 1, 0.02);
  EXPECT_TRUE(slow.low);
  EXPECT_NE(ImuRateNote(slow).find("1 Hz"), std::string::npos) << ImuRateNote(slow);
  ImuRateOptions o;
  o.low_below_hz = 20;
  EXPECT_TRUE(MeasureImuRate(Stamps(10, 400), o).low);
}

TEST(ImuRate, NoIntervalsIsNoRate) {
  EXPECT_FALSE(std::isfinite(MeasureImuRate({}).hz));
  EXPECT_FALSE(MeasureImuRate(Stamps(40, 1)).low);
}

}  // namespace
}  // namespace navfuse
