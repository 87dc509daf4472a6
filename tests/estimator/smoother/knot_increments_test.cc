#include "estimator/smoother/knot_increments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace navfuse {
namespace smoother {
namespace {

// Samples every period_s over [from_s, to_s] at a constant yaw rate and accelerations.
std::vector<ImuPoint> ConstantSamples(double from_s, double to_s, double period_s,
                                      double yaw_rate = 0.1, double ax = 1.0, double ay = 0.5,
                                      double g_sin_pitch = 0.2) {
  std::vector<ImuPoint> out;
  for (int i = 0;; ++i) {
    const double t = from_s + i * period_s;
    if (t > to_s + 1e-9) break;
    ImuPoint q;
    q.t = t;
    q.yaw_rate = yaw_rate;
    q.ax = ax;
    q.ay = ay;
    q.g_sin_pitch = g_sin_pitch;
    out.push_back(q);
  }
  return out;
}

TEST(KnotIncrements, ConstantRateSamplesGiveExactIncrements) {
  const double dt = 0.2;
  const std::vector<ImuPoint> imu = ConstantSamples(0.0, 2.0, 0.025);
  const int K = 11;
  const KnotIncrements inc = IntegrateKnotIncrements(imu, K, dt, SmootherOptions());
  ASSERT_EQ(inc.dpsi.size(), 10u);
  ASSERT_EQ(inc.accel.size(), 10u);
  ASSERT_EQ(inc.lateral.size(), 10u);
  ASSERT_EQ(inc.covered_s.size(), 10u);
  for (int k = 0; k + 1 < K; ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(inc.covered_s[k], dt, 1e-12);
    EXPECT_NEAR(inc.dpsi[k], 0.1 * dt, 1e-12);
    EXPECT_NEAR(inc.accel[k].accel_dt_m_s, 1.0 * dt, 1e-12);
    EXPECT_NEAR(inc.accel[k].omega_sq_dt_rad2_s, 0.01 * dt, 1e-12);
    EXPECT_NEAR(inc.accel[k].gravity_dt_m_s, 0.2 * dt, 1e-12);
    EXPECT_NEAR(inc.accel[k].dt_s, dt, 1e-12);
    const LateralIncrement& l = inc.lateral[k];
    EXPECT_NEAR(l.accel_y_mean_m_s2, 0.5, 1e-12);
    // The rate's weights towards the two knots split the interval and sum to the mean rate.
    EXPECT_NEAR(l.weight_c0 + l.weight_c1, 1.0, 1e-12);
    EXPECT_NEAR(l.weight_c0, 0.5, 1e-12);
    EXPECT_NEAR(l.omega_w0_rad_s + l.omega_w1_rad_s, 0.1, 1e-12);
    // The fitted rate is the same at every knot: no yaw acceleration.
    EXPECT_NEAR(l.omega_dot_mean_rad_s2, 0.0, 1e-10);
    // Noise-free samples: no noise in the accelerations' share or the rate's.
    EXPECT_NEAR(l.omega_dot_variance_rad2_s4, 0.0, 1e-20);
    EXPECT_EQ(inc.accel[k].accel_noise_fraction, 0.0);
  }
}

// Turns sampled at 1 Hz: the trapezoid's error on the yaw integral, against the exact integral of
// the rate, is what YawIntegralError estimates; at 40 Hz it is 1600 times smaller.
TEST(KnotIncrements, YawIntegralErrorEstimatesTheTrapezoidsError) {
  const double w = 0.4;  // rad/s: a turn of about 8 s
  auto rate = [&](double t) { return 0.3 * std::sin(w * t) * std::sin(w * t); };
  for (double hz : {1.0, 40.0}) {
    std::vector<ImuPoint> imu;
    double trapezoid = 0;
    for (int i = 0; i <= static_cast<int>(60 * hz); ++i) {
      ImuPoint q;
      q.t = i / hz;
      q.yaw_rate = rate(q.t);
      if (!imu.empty()) trapezoid += 0.5 * (imu.back().yaw_rate + q.yaw_rate) / hz;
      imu.push_back(q);
    }
    const double t_end = imu.back().t;
    const double exact = 0.15 * t_end - 0.15 * std::sin(2 * w * t_end) / (2 * w);
    const double error = YawIntegralError(imu, 2.0);
    EXPECT_NEAR(error, trapezoid - exact, 0.1 * std::abs(trapezoid - exact) + 1e-12) << hz;
    if (hz < 2) EXPECT_GT(std::abs(error), 1e-3);
  }
  std::vector<ImuPoint> gap(3);
  gap[1].t = 1.0;
  gap[2].t = 10.0;  // beyond max_step_s: left out
  gap[1].yaw_rate = 1.0;
  EXPECT_EQ(YawIntegralError(gap, 2.0), 0.0);
}

TEST(KnotIncrements, ASampleGapLeavesIntervalsUncovered) {
  const double dt = 0.2;
  // Samples over [0, 1] and [2, 3]: each stands for at most 0.25 s beyond its time, so the
  // samples cover up to 1.25 s and from 1.75 s.
  std::vector<ImuPoint> imu = ConstantSamples(0.0, 1.0, 0.025);
  const std::vector<ImuPoint> after = ConstantSamples(2.0, 3.0, 0.025);
  imu.insert(imu.end(), after.begin(), after.end());
  const int K = 16;
  const KnotIncrements inc = IntegrateKnotIncrements(imu, K, dt, SmootherOptions());
  EXPECT_NEAR(inc.covered_s[5], 0.2, 1e-9);   // [1.0, 1.2]: the last sample's hold
  EXPECT_NEAR(inc.covered_s[6], 0.05, 1e-9);  // [1.2, 1.4]: held up to 1.25
  EXPECT_EQ(inc.covered_s[7], 0.0);           // [1.4, 1.6]: nothing
  EXPECT_EQ(inc.dpsi[7], 0.0);
  EXPECT_EQ(inc.accel[7].dt_s, 0.0);
  EXPECT_NEAR(inc.covered_s[8], 0.05, 1e-9);  // [1.6, 1.8]: from 1.75
  EXPECT_NEAR(inc.covered_s[9], 0.2, 1e-9);
  // Every covered second carries the rate: the turn is not invented across the gap.
  const double covered = std::accumulate(inc.covered_s.begin(), inc.covered_s.end(), 0.0);
  const double turn = std::accumulate(inc.dpsi.begin(), inc.dpsi.end(), 0.0);
  EXPECT_NEAR(covered, 2.5, 1e-9);
  EXPECT_NEAR(turn, 0.1 * covered, 1e-12);
}

TEST(KnotIncrements, SampleHoldIsBoundedByMaxSampleHold) {
  const double dt = 0.2;
  std::vector<ImuPoint> imu = ConstantSamples(0.0, 1.0, 0.025);
  const std::vector<ImuPoint> after = ConstantSamples(2.0, 3.0, 0.025);
  imu.insert(imu.end(), after.begin(), after.end());
  SmootherOptions o;
  o.knots.max_sample_hold_s = 0.1;
  const KnotIncrements inc = IntegrateKnotIncrements(imu, 16, dt, o);
  EXPECT_NEAR(inc.covered_s[5], 0.1, 1e-9);  // [1.0, 1.2]: held to 1.1 only
  EXPECT_EQ(inc.covered_s[6], 0.0);
  EXPECT_EQ(inc.covered_s[8], 0.0);
  EXPECT_NEAR(inc.covered_s[9], 0.1, 1e-9);  // [1.8, 2.0]: from 1.9
  // Between samples the hold reaches the midpoint, whatever the bound.
  EXPECT_NEAR(inc.covered_s[2], 0.2, 1e-9);
}

TEST(KnotIncrements, WhiteNoiseOnLateralAccelSetsTheMeansVariance) {
  // 40 Hz for 60 s with white a_y noise of 0.1 m/s^2: 8 samples per interval, so the mean's
  // variance is 0.01 / 8.
  const double dt = 0.2, sigma = 0.1;
  std::vector<ImuPoint> imu = ConstantSamples(0.0, 60.0, 0.025);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (ImuPoint& q : imu) q.ay += sigma * n01(rng);
  const int K = 301;
  const KnotIncrements inc = IntegrateKnotIncrements(imu, K, dt, SmootherOptions());
  std::vector<double> v;
  for (int k = 20; k + 20 < K - 1; ++k) v.push_back(inc.lateral[k].accel_y_mean_variance_m2_s4);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  EXPECT_NEAR(v[v.size() / 2], sigma * sigma / 8, 0.25 * sigma * sigma / 8);
}

// The outage re-solve takes the smoother's increments only for the very same samples.
TEST(KnotIncrements, SameSamplesIsBitForBit) {
  std::vector<ImuPoint> a = ConstantSamples(0.0, 1.0, 0.025);
  a[3].pitch_rate = kNaN;  // NaN is the same as NaN
  std::vector<ImuPoint> b = a;
  EXPECT_TRUE(SameSamples(a, b));
  b[7].mag.z() += 1e-12;
  EXPECT_FALSE(SameSamples(a, b));
  b = a;
  b[5].mag_ok = !b[5].mag_ok;
  EXPECT_FALSE(SameSamples(a, b));
  b = a;
  b.pop_back();
  EXPECT_FALSE(SameSamples(a, b));
}

}  // namespace
}  // namespace smoother
}  // namespace navfuse
