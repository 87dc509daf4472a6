#include "estimator/common/attitude.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "estimator/common/numeric.h"

namespace navfuse {
namespace {

// A flat town drive of 40 blocks: cruise at 10 m/s, brake at 1.5 m/s^2 to 4, 6 or 8 m/s, turn
// 90 deg at 0.1-0.4 rad/s, speed up again at 1 m/s^2. The IMU sits 1.2 m ahead of the rear axle
// (accel x holds -omega^2 x_c); its pitch has a constant error plus 2 deg per m/s^2 of the
// acceleration low-passed over 16 s, as the VN-100's: nose down in every turn, after braking.
// Roll and pitch with 0.006 deg of white noise: the test looks for a bias, not the scatter.
constexpr double kPitchErrorDeg = 0.3;
std::vector<ImuSample> TownDriveWithLeakingPitch() {
  constexpr double kDt = 0.025, kXc = 1.2, kGain = 2.0 * kDeg, kTau = 16.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ImuSample> imu;
  double t = 0, low_passed = 0;
  for (int b = 0; b < 40; ++b) {
    const double v_turn = 4.0 + 2.0 * (b % 3), rate = 0.1 + 0.1 * (b % 4);
    // (seconds, acceleration m/s^2, yaw rate rad/s)
    const struct {
      double s, accel, yaw_rate;
    } block[] = {{20.0, 0.0, 0.0},
                 {(10.0 - v_turn) / 1.5, -1.5, 0.0},
                 {kPi / 2 / rate, 0.0, rate},
                 {10.0 - v_turn, 1.0, 0.0}};
    for (const auto& seg : block)
      for (double u = 0; u < seg.s; u += kDt, t += kDt) {
        low_passed += (1.0 - std::exp(-kDt / kTau)) * (seg.accel - low_passed);
        ImuSample s;
        s.t_s = 1.7e9 + t;
        s.gyro_rad_s = Eigen::Vector3d(0.0008, -0.0006, 0.0015 + seg.yaw_rate) +
                       0.0005 * Eigen::Vector3d(n(rng), n(rng), n(rng));
        s.accel_m_s2 = Eigen::Vector3d(seg.accel - seg.yaw_rate * seg.yaw_rate * kXc, 0, -9.81);
        s.accel_m_s2.x() += 0.05 * n(rng);
        s.roll_rad = 0.1 * kDeg + 0.0001 * n(rng);
        s.pitch_rad = kPitchErrorDeg * kDeg + kGain * low_passed + 0.0001 * n(rng);
        s.yaw_rad = 0;
        imu.push_back(s);
      }
  }
  return imu;
}

// Taken as a constant, the pitch error the turns show is the braking's, not the drive's mean:
// here, every turn just after braking, the shift misses it by 0.33 deg (0.056 m/s^2 of accel
// bias). Fitted beside the pitch's response to the acceleration, the shift is the constant's.
TEST(EstimateTiltCorrectionTest, PitchFollowingTheAccelerationLeavesTheShiftAtItsConstant) {
  const std::vector<ImuSample> imu = TownDriveWithLeakingPitch();
  const TiltCorrection constant = EstimateTiltCorrection(imu);
  ASSERT_TRUE(constant.applied) << constant.note;
  EXPECT_GT(std::fabs(constant.pitch_rad + kPitchErrorDeg * kDeg), 0.2 * kDeg) << constant.note;

  const TiltCorrection c = EstimateTiltCorrection(imu, 16.0);
  ASSERT_TRUE(c.applied) << c.note;
  EXPECT_NEAR(c.pitch_rad, -kPitchErrorDeg * kDeg, 0.01 * kDeg) << c.note;
  EXPECT_LT(c.sigma_pitch_rad, 0.005 * kDeg) << c.note;
  // The roll is fitted as before.
  EXPECT_DOUBLE_EQ(c.roll_rad, constant.roll_rad);
}

}  // namespace
}  // namespace navfuse
