#include "factors/magnetometer_factor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>

#include "tests/factors/factor_test_util.h"

namespace navfuse {
namespace {

// The raw reading of a tilted car with heading psi in a field of horizontal strength bh and
// vertical (down) strength bz, through hard iron b and soft iron S (body frame x fwd, y right,
// z down): corrected = R_body_from_nav * field, raw = S^-1 corrected + b.
MagnetometerSample Raw(double psi, double d, double roll, double pitch, const Eigen::Vector3d& b,
                       const Eigen::Matrix3d& s, double bh, double bz) {
  const double mh = psi - d;  // magnetic heading
  // Field in the local NED frame of the magnetic meridian, then rotated into the body.
  const Eigen::Vector3d field_ned(bh, 0.0, bz);
  const Eigen::Matrix3d r_nav_from_body = (Eigen::AngleAxisd(mh, Eigen::Vector3d::UnitZ()) *
                                           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                              .toRotationMatrix();
  const Eigen::Vector3d corrected = r_nav_from_body.transpose() * field_ned;
  MagnetometerSample sample;
  sample.mag_gauss = s.inverse() * corrected + b;
  sample.roll_rad = roll;
  sample.pitch_rad = pitch;
  return sample;
}

TEST(MagnetometerFactor, ZeroAtConsistentTiltedState) {
  const Eigen::Vector3d b(0.14, 0.07, -0.03);
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  s << 5.1, 0.3, 0.05, 0.3, 4.6, -0.1, 0.05, -0.1, 4.9;
  const double d = -0.25;
  for (double psi : {0.0, 0.7, 2.0, -2.5}) {
    const MagnetometerSample sample = Raw(psi, d, 0.04, -0.06, b, s, 1.0, 2.4);
    std::unique_ptr<ceres::CostFunction> f(
        MagnetometerFactor::Create(sample, 1.0, Eigen::Matrix2d::Identity() * 0.01));
    const Eigen::VectorXd r = testing::Evaluate(*f, {{psi},
                                                     {b.x(), b.y(), b.z()},
                                                     {s(0, 0), s(0, 1), s(1, 1)},
                                                     {s(0, 2), s(1, 2), s(2, 2)},
                                                     {d}});
    EXPECT_NEAR(r.norm(), 0.0, 1e-9) << "psi " << psi;
  }
}

TEST(MagnetometerFactor, HeadingMatchesSeedFormula) {
  // Untilted, identity calibration: atan2(-h_y, h_x) is the magnetic heading.
  const MagnetometerSample sample =
      Raw(1.0, 0.2, 0.0, 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 0.2, 0.45);
  const double heading = std::atan2(-sample.mag_gauss.y(), sample.mag_gauss.x());
  EXPECT_NEAR(heading, 0.8, 1e-12);
}

TEST(MagnetometerFactor, WhitenedWithCorrelatedCovariance) {
  std::mt19937 rng(5);
  const Eigen::Matrix2d cov = testing::RandomCovariance<2>(&rng, 0.1);
  const Eigen::Matrix3d s = Eigen::Matrix3d::Identity() * 5.0;
  const MagnetometerSample sample = Raw(0.3, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), s, 1.0, 2.0);
  std::unique_ptr<ceres::CostFunction> f(MagnetometerFactor::Create(sample, 1.0, cov));
  const double psi_wrong = 0.4;
  const Eigen::VectorXd r = testing::Evaluate(
      *f, {{psi_wrong}, {0.0, 0.0, 0.0}, {5.0, 0.0, 5.0}, {0.0, 0.0, 5.0}, {0.0}});
  const Eigen::Vector2d e(std::cos(0.3) - std::cos(psi_wrong),
                          -std::sin(0.3) + std::sin(psi_wrong));
  EXPECT_NEAR(r.squaredNorm(), e.dot(cov.inverse() * e), 1e-9 * e.dot(cov.inverse() * e));
}

TEST(MagnetometerFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(6);
  MagnetometerSample sample;
  sample.mag_gauss = Eigen::Vector3d(0.31, -0.12, 0.52);
  sample.roll_rad = 0.05;
  sample.pitch_rad = -0.08;
  std::unique_ptr<ceres::CostFunction> f(
      MagnetometerFactor::Create(sample, 1.0, testing::RandomCovariance<2>(&rng, 0.2)));
  testing::ExpectGradientsMatch(
      *f, {{1.2}, {0.1, 0.05, -0.02}, {5.0, 0.2, 4.7}, {0.1, -0.05, 4.8}, {-0.25}});
}

}  // namespace
}  // namespace navfuse
