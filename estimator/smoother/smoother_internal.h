// The types the smoother's steps pass to one another (smoother.cc strings them together):
// the prepared drive, the values of every parameter block, and small helpers they share.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "estimator/common/attitude.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "estimator/smoother/knot_increments.h"
#include "estimator/smoother/smoother.h"
#include "factors/magnetometer_factor.h"

namespace navfuse {
namespace smoother {

using Clock = std::chrono::steady_clock;
inline double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

// a wrapped into [-pi, pi] (std::remainder; the ends as it leaves them).
inline double Wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// sqrt(v), NaN for a negative variance.
inline double Sqrt0(double v) { return v >= 0 ? std::sqrt(v) : kNaN; }

inline bool InAny(double t, const std::vector<std::pair<double, double>>& spans) {
  for (const auto& s : spans)
    if (t >= s.first && t <= s.second) return true;
  return false;
}

// The marginals are computed (marginals.cc): the solves keep their normal equations for them.
inline bool ComputesMarginals(const SmootherOptions& o) {
  return o.marginals.compute_covariance || o.marginals.compute_trajectory_sigma;
}

struct FixPoint {
  double t = 0;  // receive time, s since the first IMU sample
  double unix_s = 0;
  Eigen::Vector2d en = Eigen::Vector2d::Zero();
  double sigma_m = 0;
  double speed = kNaN, course = kNaN;
  double hdop = kNaN;
  bool receiver_velocity = false;  // speed and course from the receiver, not differenced
  bool excluded = false;
};

// Everything computed once from the drive: the samples, the knot increments, per-knot flags.
struct Prepared {
  double t0_unix = 0;
  double dt = 0.2;
  int num_knots = 0;
  double bias_dt = 2.0;
  int num_bias = 0;
  LocalFrame frame{0.0, 0.0};
  std::vector<ImuPoint> imu;
  std::vector<FixPoint> fixes;
  std::vector<bool> gps_altitude_suspect;  // per Drive::gps fix (gps_altitude.h)
  KnotIncrements inc;                      // per interval k (knot k to k+1)
  std::vector<int> bias_index;             // per interval: its bias knot
  // Per knot.
  std::vector<MagnetometerSample> mag;
  std::vector<char> mag_measured;  // the knot has magnetometer samples
  std::vector<char> mag_ok;        // ...and its factor is used (not a transient)
  std::vector<char> stationary;
  double inclination_deg = 66.0;
  double mean_roll = 0, mean_pitch = 0;
  TiltCorrection tilt;  // the IMU's roll/pitch against the gyro's (level_from_gyro)
  std::vector<std::string> notes;
};

// The values of every parameter block.
struct State {
  std::vector<double> heading, speed, gyro_bias, accel_bias;
  std::vector<std::array<double, 2>> position;
  std::vector<std::array<double, 2>> wander;  // GPS wander knots
  std::array<double, 3> hard_iron{0, 0, 0};
  std::array<double, 3> soft_h{1, 0, 1};  // s_xx, s_xy, s_yy
  std::array<double, 3> soft_v{0, 0, 1};  // s_xz, s_yz, s_zz
  double heading_offset = 0, velocity_scale = 1, x_c = 1, time_offset = 0, lateral_bias = 0;
  double accel_x_arm = 1;  // accel x's centripetal arm (accel_x_arm_is_x_c false), m
  double antenna_x = 0;    // GPS antenna ahead of the rear axle, m
  double mount_yaw = 0;    // the IMU's x axis left of the car's forward, rad
};

// The horizontal soft iron's sqrt(det), 1 / gauss: the corrected field over it is in gauss (the
// solve's gauge has B_h = 1 at determinant 1); floored so that a degenerate iron stays finite.
inline double SoftIronScale(const State& s) {
  return std::sqrt(std::max(1e-12, s.soft_h[0] * s.soft_h[2] - s.soft_h[1] * s.soft_h[1]));
}

// The block accel x's centripetal term uses: x_c, or its own arm (accel_x_arm_is_x_c false).
inline double* AccelXArm(State* s, bool is_x_c) { return is_x_c ? &s->x_c : &s->accel_x_arm; }
inline const double* AccelXArm(const State& s, bool is_x_c) {
  return is_x_c ? &s.x_c : &s.accel_x_arm;
}

// How many knot intervals make span_s (at least one).
inline int KnotIntervals(const Prepared& p, double span_s) {
  return std::max(1, static_cast<int>(std::lround(span_s / p.dt)));
}

}  // namespace smoother
}  // namespace navfuse
