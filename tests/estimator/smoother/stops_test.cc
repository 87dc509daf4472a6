// FindStops where no fix is near: a stop told from the IMU alone, by what the drive's
// GPS-confirmed stops look like.
#include "estimator/smoother/stops.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "estimator/smoother/knot_increments.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace {

using smoother::FixPoint;
using smoother::ImuPoint;
using smoother::Prepared;

constexpr double kImuDt = 0.025;  // 40 Hz, s
constexpr double kEnd = 150.0;    // s

// A car that stands 0-30 s with fixes, drives, and stands or creeps (what `gap` says, speed
// in m/s) 70-100 s inside a fix gap 60-120 s. The engine idles with 0.45 m/s^2 of vibration,
// more than the road gives at speed; moving, the road turns and pitches the car slowly.
Prepared HandMadeDrive(const std::function<double(double)>& gap_speed, double imu_dt = kImuDt) {
  auto speed = [&](double t) {
    if (t < 30) return 0.0;
    if (t < 40) return t - 30;
    if (t < 60) return 10.0;
    if (t < 70) return 10.0 - (10.0 - gap_speed(70)) * (t - 60) / 10;
    if (t < 100) return gap_speed(t);
    if (t < 110) return gap_speed(100) + (10.0 - gap_speed(100)) * (t - 100) / 10;
    return 10.0;
  };
  Prepared p;
  p.dt = 0.2;
  p.num_knots = static_cast<int>(kEnd / p.dt) + 1;
  uint32_t seed = 7;
  auto noise = [&seed]() {  // uniform in [-1, 1]
    seed = seed * 1664525u + 1013904223u;
    return 2.0 * (seed >> 8) / double(1u << 24) - 1.0;
  };
  for (double t = 0; t <= kEnd; t += imu_dt) {
    const double v = speed(t), moving = v > 0.05 ? 1.0 : 0.0;
    ImuPoint q;
    q.t = t;
    const double shake = 0.64 * std::sin(2 * kPi * 17.3 * t);  // idle: std 0.45 m/s^2
    q.ax = (speed(t + 0.01) - speed(t - 0.01)) / 0.02 + shake + 0.1 * noise();
    q.ay = shake + 0.1 * noise();
    // White gyro noise (its 0.2 s means stay small) plus, moving, the road's slow rotation.
    q.yaw_rate = 0.001 + 0.003 * noise() + moving * 0.006 * std::sin(2 * kPi * 0.4 * t);
    q.pitch_rate = 0.003 * noise() + moving * 0.006 * std::sin(2 * kPi * 0.7 * t + 1);
    p.imu.push_back(q);
  }
  for (double t = 0.5; t <= kEnd; t += 1.0) {
    if (t > 60 && t < 120) continue;
    FixPoint f;
    f.t = t;
    f.speed = speed(t);
    p.fixes.push_back(f);
  }
  p.inc = smoother::IntegrateKnotIncrements(p.imu, p.num_knots, p.dt, SmootherOptions());
  return p;
}

// The share of the knots between t0 and t1 (s) set stationary.
double StillShare(const Prepared& p, double t0, double t1) {
  int n = 0, still = 0;
  for (int k = 0; k < p.num_knots; ++k) {
    if (k * p.dt < t0 || k * p.dt > t1) continue;
    ++n;
    still += p.stationary[k];
  }
  return double(still) / n;
}

// An idle that shakes more than 0.2 m/s^2 inside a fix gap: as still as the stop the fixes
// confirmed (its vibration and its slow rotation), so a stop. By the vibration's absolute limit
// alone (rotation_factor 0) it was taken for driving.
TEST(Stops, ShakyIdleWithoutFixesIsAStopLikeTheConfirmedOne) {
  Prepared p = HandMadeDrive([](double) { return 0.0; });
  smoother::FindStops(SmootherOptions(), &p);
  EXPECT_GT(StillShare(p, 1, 29), 0.9);   // confirmed by the fixes
  EXPECT_GT(StillShare(p, 72, 98), 0.9);  // from the IMU alone
  EXPECT_EQ(StillShare(p, 41, 59), 0.0);
  EXPECT_EQ(StillShare(p, 111, 149), 0.0);
  SmootherOptions vibration_only;
  vibration_only.stops.rotation_factor = 0;
  Prepared q = HandMadeDrive([](double) { return 0.0; });
  smoother::FindStops(vibration_only, &q);
  EXPECT_GT(StillShare(q, 1, 29), 0.9);
  EXPECT_EQ(StillShare(q, 72, 98), 0.0);
}

// At 10 Hz a knot interval holds two samples, whose mean keeps the engine's vibration: the slow
// rotation no longer widens the vibration's limit, and the shaky idle in the gap is not a stop,
// as with the vibration alone (rotation_factor 0); nor is the creep.
TEST(Stops, TwoSamplesAKnotDoNotWidenTheVibrationsLimit) {
  for (double gap_speed : {0.0, 1.0}) {
    Prepared p = HandMadeDrive([&](double) { return gap_speed; }, 0.1);
    smoother::FindStops(SmootherOptions(), &p);
    SmootherOptions vibration_only;
    vibration_only.stops.rotation_factor = 0;
    Prepared q = HandMadeDrive([&](double) { return gap_speed; }, 0.1);
    smoother::FindStops(vibration_only, &q);
    EXPECT_EQ(p.stationary, q.stationary) << gap_speed;
    EXPECT_GT(StillShare(p, 1, 29), 0.9);
    EXPECT_EQ(StillShare(p, 60, 120), 0.0) << gap_speed;
    bool noted = false;
    for (const std::string& n : p.notes)
      noted |= n.find("2 IMU samples a knot") != std::string::npos;
    EXPECT_TRUE(noted);
  }
}

// Creeping at 1 m/s inside the gap shakes like the idle and is slow by accel x's count, but
// the road turns and pitches the car: not a stop.
TEST(Stops, CreepingWithoutFixesIsNotAStop) {
  Prepared p = HandMadeDrive([](double) { return 1.0; });
  smoother::FindStops(SmootherOptions(), &p);
  EXPECT_GT(StillShare(p, 1, 29), 0.9);
  EXPECT_EQ(StillShare(p, 60, 120), 0.0);
}

// A 20 s stop in which the IMU's own pitch settles by 0.5 deg while the pitch gravity is taken out
// with (the gyro's) moves by 0.1 deg: the drift the accel bias's sigma carries is the latter's,
// as the stop pins the bias to that pitch.
TEST(Stops, PitchDriftAtStopsIsThatOfThePitchGravityIsTakenOutWith) {
  Prepared p;
  p.dt = 0.2;
  p.num_knots = 201;  // 40 s
  p.stationary.assign(p.num_knots, 0);
  for (int k = 50; k < 150; ++k) p.stationary[k] = 1;  // 10-30 s
  for (double t = 0; t <= 40.0; t += kImuDt) {
    ImuPoint q;
    q.t = t;
    const double f = std::clamp((t - 10.0) / 20.0, 0.0, 1.0);
    q.imu_pitch = 0.5 * f * kDeg;
    q.g_sin_pitch = kGravity * std::sin(0.1 * f * kDeg);
    p.imu.push_back(q);
  }
  int stops = 0;
  const double drift = smoother::PitchDriftAtStops(p, 8.0, &stops);
  // The means of the first and the last second sit 0.5 s inside the stop's 19.8 s.
  EXPECT_NEAR(drift / kDeg, 0.1 * 18.8 / 20.0, 0.003);
  EXPECT_EQ(stops, 1);
  EXPECT_TRUE(std::isnan(smoother::PitchDriftAtStops(p, 25.0)));  // no stop that long
}

}  // namespace
}  // namespace navfuse
