// The IMU pre-integrated between trajectory knots (after GTSAM's PreintegratedImuMeasurements,
// which is kept apart from its factor): per knot interval the heading increment, the accel x
// sums of the accel-velocity factor, the lateral means of the lateral factor and the time the
// samples cover. The factors consume the result; they never see a sample.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "drivers/samples.h"
#include "estimator/smoother/smoother.h"
#include "factors/accel_velocity_factor.h"
#include "factors/lateral_accel_factor.h"

namespace navfuse {
namespace smoother {

// One IMU sample as the smoother uses it (PrepareDrive fills it from an ImuSample).
struct ImuPoint {
  double t = 0;            // s since the first IMU sample
  double yaw_rate = 0;     // rad/s
  double ax = 0, ay = 0;   // m/s^2 (ay with gravity from roll removed when attitude is used)
  double g_sin_pitch = 0;  // m/s^2
  double roll = 0, pitch = 0;
  double pitch_rate = kNaN;  // Euler pitch rate from the gyro, rad/s (NaN: no gyro y)
  double imu_pitch = 0;      // the IMU's own pitch, rad (pitch may be the gyro's)
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();
  bool mag_ok = false;
};

// Per interval k, from knot k (time k dt) to knot k + 1.
struct KnotIncrements {
  std::vector<double> dpsi;               // integral of the yaw rate, rad
  std::vector<AccelIncrement> accel;      // accel-velocity factor's sums
  std::vector<LateralIncrement> lateral;  // lateral factor's means and noise
  std::vector<double> covered_s;          // time the samples stand for, s (< dt across gaps)
  // The accel (m/s) and lateral (m/s^2) factors' sigma at least this: the samples' own white
  // noise in the increment (0 unless knots.sample_noise_floors_sigma).
  std::vector<double> accel_sigma_floor, lateral_sigma_floor;
};

// True where a and b hold the same samples, bit for bit.
bool SameSamples(const std::vector<ImuPoint>& a, const std::vector<ImuPoint>& b);

// Integrates imu (times increasing, from 0) over num_knots knots dt apart. Each sample stands
// for the span between the midpoints to its neighbours, at most max_sample_hold_s either side.
KnotIncrements IntegrateKnotIncrements(const std::vector<ImuPoint>& imu, int num_knots, double dt,
                                       const SmootherOptions& o);

// The discretisation error of the yaw rate's integral over the whole drive (trapezoid minus
// exact), rad: Richardson's estimate (I_2h - I_h) / 3 from the trapezoid over every sample and over
// every other one, steps longer than max_step_s left out. It follows the turns (one sign for a
// loop), so at a low IMU rate it reads as a gyro bias of this over the drive's duration.
double YawIntegralError(const std::vector<ImuPoint>& imu, double max_step_s);

}  // namespace smoother
}  // namespace navfuse
