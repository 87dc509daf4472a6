#include "estimator/smoother/gyro_pitch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "estimator/common/numeric.h"

namespace navfuse {
namespace smoother {
namespace {

// A level road at 40 Hz, accelerating and braking in 20-60 s spells, a gyro with a pitch-rate
// bias: the IMU's pitch follows the forward acceleration low-passed over tau_s by gain_deg per
// m/s^2 (as the VN-100's does).
std::vector<ImuPoint> LevelDriveWithAhrsResponse(double gain_deg, double tau_s) {
  std::vector<ImuPoint> v;
  double lp = 0;
  const double dt = 0.025;
  for (int i = 0; i < 40 * 900; ++i) {
    ImuPoint q;
    q.t = i * dt;
    const double a = 1.2 * std::sin(2 * kPi * q.t / 80) + 0.6 * std::sin(2 * kPi * q.t / 37 + 1);
    lp += (1 - std::exp(-dt / tau_s)) * (a - lp);
    const double imu_pitch = gain_deg * kDeg * lp;
    q.ax = a;  // level: accel x is the acceleration
    q.g_sin_pitch = kGravity * std::sin(imu_pitch);
    q.pitch = q.imu_pitch = imu_pitch;
    q.pitch_rate = 2e-5;  // the gyro's bias, rad/s: a ramp the 30 s hold takes out
    v.push_back(q);
  }
  return v;
}

double RmsPitchDeg(const std::vector<ImuPoint>& v) {
  double s = 0;
  for (const ImuPoint& q : v) s += std::pow(std::asin(q.g_sin_pitch / kGravity) / kDeg, 2);
  return std::sqrt(s / v.size());
}

TEST(GyroPitch, TheAhrsResponseToAccelerationIsFittedAndClearedFromTheReference) {
  SmootherModelOptions m;
  std::vector<ImuPoint> cleared = LevelDriveWithAhrsResponse(2.0, 16.0);
  std::vector<ImuPoint> held = cleared;
  std::string note;
  GyroAidedPitch(m, 0.2, &cleared, &note);
  std::printf("%s\n", note.c_str());
  EXPECT_NE(note.find("taken out"), std::string::npos) << note;
  m.pitch_response_time_s = 0;
  GyroAidedPitch(m, 0.2, &held, &note);
  EXPECT_TRUE(note.empty());
  const double before = RmsPitchDeg(LevelDriveWithAhrsResponse(2.0, 16.0));
  std::printf("pitch RMS on a level road: IMU %.3f deg, gyro's held to it %.3f, cleared %.3f\n",
              before, RmsPitchDeg(held), RmsPitchDeg(cleared));
  // Held to the IMU's pitch over 30 s, the gyro's keeps the response's slow part (a sixth of the
  // IMU's error); cleared, half of that is left (the gain is fitted against accel x less the
  // IMU pitch's gravity, which holds the response itself, so the slowest part is cleared best).
  EXPECT_GT(RmsPitchDeg(held), 0.1 * before);
  EXPECT_LT(RmsPitchDeg(cleared), 0.6 * RmsPitchDeg(held));
}

TEST(GyroPitch, AnImuPitchWithoutResponseIsLeftAsItIs) {
  SmootherModelOptions m;
  std::vector<ImuPoint> v = LevelDriveWithAhrsResponse(0.0, 16.0);
  std::string note;
  GyroAidedPitch(m, 0.2, &v, &note);
  EXPECT_NE(note.find("too little to take out"), std::string::npos) << note;
  EXPECT_LT(RmsPitchDeg(v), 0.02);  // the gyro's bias ramp, held to a level IMU pitch
}

}  // namespace
}  // namespace smoother
}  // namespace navfuse
