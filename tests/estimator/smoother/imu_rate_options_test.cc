#include "estimator/smoother/imu_rate_options.h"

#include <gtest/gtest.h>

#include "estimator/smoother/knot_increments.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {
namespace {

TEST(FollowImuRate, FortyAndTenHertzLeaveTheOptionsAlone) {
  const SmootherOptions given;
  for (double interval : {0.025, 0.1}) {
    std::string note = "x";
    const SmootherOptions o = FollowImuRate(given, interval, &note);
    EXPECT_TRUE(note.empty()) << note;
    EXPECT_EQ(o.knots.knot_interval_s, given.knots.knot_interval_s);
    EXPECT_EQ(o.knots.max_sample_hold_s, given.knots.max_sample_hold_s);
    EXPECT_EQ(o.knots.yaw_rate_fit_half_window_s, given.knots.yaw_rate_fit_half_window_s);
    EXPECT_EQ(o.knots.yaw_rate_noise_window_s, given.knots.yaw_rate_noise_window_s);
    EXPECT_EQ(o.stops.stationary_window_s, given.stops.stationary_window_s);
  }
}

TEST(FollowImuRate, OneHertzRaisesKnotsHoldAndWindowsAndSaysSo) {
  std::string note;
  const SmootherOptions o = FollowImuRate(SmootherOptions(), 1.0, &note);
  EXPECT_DOUBLE_EQ(o.knots.knot_interval_s, 1.0);
  EXPECT_DOUBLE_EQ(o.knots.max_sample_hold_s, 0.75);
  EXPECT_DOUBLE_EQ(o.knots.yaw_rate_fit_half_window_s, 2.5);
  EXPECT_DOUBLE_EQ(o.knots.yaw_rate_noise_window_s, 8.0);
  EXPECT_DOUBLE_EQ(o.stops.stationary_window_s, o.stops.min_window_samples * 1.0);
  EXPECT_NE(note.find("knot_interval_s 0.2 -> 1 s"), std::string::npos) << note;
  SmootherOptions off;
  off.imu_rate.follow_imu_rate = false;
  EXPECT_DOUBLE_EQ(FollowImuRate(off, 1.0, &note).knots.knot_interval_s, 0.2);
  EXPECT_TRUE(note.empty());
}

// 1 Hz samples at a constant rate: with the options as given, each sample holds for 0.25 s a
// side and half of every second is uncovered (its accel increment half the truth: the
// velocity scale of 1.5-2 a 1 Hz recording gave); following the rate covers all of it.
TEST(FollowImuRate, OneHertzKnotIncrementsCoverEveryInterval) {
  std::vector<smoother::ImuPoint> imu;
  for (int i = 0; i <= 20; ++i) {
    smoother::ImuPoint q;
    q.t = i;
    q.yaw_rate = 0.2;
    q.ax = 1.0;
    imu.push_back(q);
  }
  std::string note;
  const SmootherOptions o = FollowImuRate(SmootherOptions(), 1.0, &note);
  const double dt = o.knots.knot_interval_s;
  const int K = static_cast<int>(20 / dt) + 1;
  const smoother::KnotIncrements inc = smoother::IntegrateKnotIncrements(imu, K, dt, o);
  for (int k = 0; k + 1 < K; ++k) {
    EXPECT_NEAR(inc.covered_s[k], dt, 1e-9) << k;
    EXPECT_NEAR(inc.dpsi[k], 0.2 * dt, 1e-9) << k;
    EXPECT_NEAR(inc.accel[k].accel_dt_m_s, 1.0 * dt, 1e-9) << k;
  }
  const SmootherOptions given;
  const int K5 = static_cast<int>(20 / given.knots.knot_interval_s) + 1;
  const smoother::KnotIncrements half =
      smoother::IntegrateKnotIncrements(imu, K5, given.knots.knot_interval_s, given);
  double covered = 0;
  for (double c : half.covered_s) covered += c;
  EXPECT_LT(covered, 0.6 * 20);
}

}  // namespace
}  // namespace navfuse
