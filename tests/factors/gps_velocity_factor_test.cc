#include "factors/gps_velocity_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector2d Velocity(double speed_m_s, double course_rad) {
  return speed_m_s * Eigen::Vector2d(std::sin(course_rad), std::cos(course_rad));
}

// A car with speed V(t) = v0 + vdot t, turning at omega, its
// heading psi(t) = psi0 + omega t, the
// antenna x_a ahead: its velocity at t.
struct Track {
  double v0 = 8.0, vdot = 2.0, psi0 = 30 * kDeg, omega = 0.3, x_a = 1.2;
  double V(double t) const { return v0 + vdot * t; }
  double Psi(double t) const { return psi0 + omega * t; }
  Eigen::Vector2d Antenna(double t) const {
    return Velocity(V(t), Psi(t)) +
           omega * x_a * Eigen::Vector2d(std::cos(Psi(t)), -std::sin(Psi(t)));
  }
};

// The factor's blocks for the track sampled at knots k-1 .. k+2 of interval dt (t_k = 0).
std::vector<std::vector<double>> Blocks(const Track& c, double dt, double tau) {
  return {{c.Psi(0)}, {c.Psi(dt)},  {c.V(0)},        {c.V(dt)},  {tau},
          {c.x_a},    {c.Psi(-dt)}, {c.Psi(2 * dt)}, {c.V(-dt)}, {c.V(2 * dt)}};
}

TEST(GpsVelocityFactor, ZeroAtInterpolatedVelocityAtTheReferenceOffset) {
  // Knots at t=10.0 and 10.2: 8 -> 10 m/s,
  // heading 30 -> 40 deg. A fix received at 10.35 with
  // tau = tau_ref = 0.2 was taken at 10.15 on the IMU clock: 3/4 of the way, 9.5 m/s at 37.5
  // deg (no antenna arm; the span knots at 9.8 and 10.4 only enter with tau - tau_ref).
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(Velocity(9.5, 37.5 * kDeg), 10.35, 0.2, 10.0, 0.2, 9.8, 10.4,
                                Eigen::Matrix2d::Identity() * 0.01));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{30 * kDeg},
                                                   {40 * kDeg},
                                                   {8.0},
                                                   {10.0},
                                                   {0.2},
                                                   {0.0},
                                                   {20 * kDeg},
                                                   {50 * kDeg},
                                                   {6.0},
                                                   {12.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-12);
}

TEST(GpsVelocityFactor, TimeOffsetStepsAlongTheAcceleration) {
  // Accelerating at 2 m/s^2 through a turn at 0.3 rad/s, the antenna 1.2 m ahead: the fix
  // was taken 0.04 s before the brackets' reference time. The step along the span's
  // acceleration (3.1 m/s^2) finds it to second order (0.04^2 / 2 x the jerk, about 1.5 m/s^3:
  // 0.0011 m/s, 0.011 sigma); left at the reference offset it is 0.12 m/s (1.2 sigma) off.
  const Track c;
  const double dt = 0.2, tau_ref = 0.3, t_ref = 0.05, tau = tau_ref + 0.04;
  const double t_fix = t_ref + tau_ref;
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(c.Antenna(t_fix - tau), t_fix, tau_ref, 0.0, dt, -dt, 2 * dt,
                                Eigen::Matrix2d::Identity() * 0.01));
  EXPECT_LT(testing::Evaluate(*f, Blocks(c, dt, tau)).norm(), 0.02);
  EXPECT_GT(testing::Evaluate(*f, Blocks(c, dt, tau_ref)).norm(), 1.0);
  // Straight at constant speed the step is exact.
  Track straight;
  straight.vdot = straight.omega = 0;
  std::unique_ptr<ceres::CostFunction> g(
      GpsVelocityFactor::Create(straight.Antenna(0.0), t_fix, tau_ref, 0.0, dt, -dt, 2 * dt,
                                Eigen::Matrix2d::Identity() * 0.01));
  EXPECT_NEAR(testing::Evaluate(*g, Blocks(straight, dt, tau)).norm(), 0.0, 1e-12);
}

TEST(GpsVelocityFactor, HeadingUnwrappedAcrossNorthMatchesCourse) {
  // Heading runs 359 -> 361 deg (unwrapped); the receiver says course 0.5 deg.
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(Velocity(5.0, 0.5 * kDeg), 0.15, 0.0, 0.0, 0.2, -0.2, 0.4,
                                Eigen::Matrix2d::Identity() * 0.01));
  const Eigen::VectorXd r = testing::Evaluate(*f, {{359 * kDeg},
                                                   {361 * kDeg},
                                                   {5.0},
                                                   {5.0},
                                                   {0.0},
                                                   {0.0},
                                                   {358 * kDeg},
                                                   {362 * kDeg},
                                                   {5.0},
                                                   {5.0}});
  EXPECT_NEAR(r.norm(), 0.0, 1e-9);
}

TEST(GpsVelocityFactor, AntennaAheadOfTheAxleMovesSidewaysInTurns) {
  // A right turn of 0.5 rad/s, 10 m/s
  // heading north: an antenna 1.5 m ahead moves at
  // (0.75, 10) m/s, its course 4.3 deg right of the heading.
  const double w = 0.5, dt = 0.2;
  const double h0 = -0.5 * w * dt, h1 = 0.5 * w * dt;  // 0 at the midpoint
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(Eigen::Vector2d(0.75, 10.0), 0.1, 0.0, 0.0, dt, -dt, 2 * dt,
                                Eigen::Matrix2d::Identity() * 0.01));
  const std::vector<double> ha{h0 - w * dt}, hb{h1 + w * dt};
  EXPECT_NEAR(
      testing::Evaluate(*f, {{h0}, {h1}, {10.0}, {10.0}, {0.0}, {1.5}, ha, hb, {10.0}, {10.0}})
          .norm(),
      0.0, 1e-12);
  EXPECT_NEAR(
      testing::Evaluate(*f, {{h0}, {h1}, {10.0}, {10.0}, {0.0}, {0.0}, ha, hb, {10.0}, {10.0}})
          .norm(),
      7.5, 1e-9);
}

TEST(GpsVelocityFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(21);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 0.2);
  const Eigen::Vector2d z(3.0, -1.0);
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(z, 0.1, 0.0, 0.0, 0.2, -0.2, 0.4, cov));
  // Midpoint of the knots: 6 m/s at 90 deg, (6, 0) m/s; turning right at 20 deg / 0.2 s with
  // the antenna 1 m ahead: sideways (0, -omega) m/s.
  const Eigen::VectorXd r = testing::Evaluate(*f, {{80 * kDeg},
                                                   {100 * kDeg},
                                                   {5.0},
                                                   {7.0},
                                                   {0.0},
                                                   {1.0},
                                                   {60 * kDeg},
                                                   {120 * kDeg},
                                                   {3.0},
                                                   {9.0}});
  const Eigen::Vector2d e = Velocity(6.0, 90 * kDeg) + Eigen::Vector2d(0.0, -20 * kDeg / 0.2) - z;
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(GpsVelocityFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(22);
  std::unique_ptr<ceres::CostFunction> f(
      GpsVelocityFactor::Create(Eigen::Vector2d(4.0, 7.0), 10.13, 0.03, 10.0, 0.2, 9.8, 10.4,
                                testing::RandomCovariance<2>(&rng, 0.3)));
  testing::ExpectGradientsMatch(
      *f, {{0.5}, {0.62}, {8.1}, {8.6}, {0.05}, {1.4}, {0.41}, {0.73}, {7.7}, {9.0}});
}

}  // namespace
}  // namespace navfuse
