#include "estimator/classical/mag_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "drivers/recording.h"
#include "estimator/classical/baseline.h"
#include "estimator/common/numeric.h"
#include "estimator/simulation/simulator.h"
#include "tests/imu_decimation.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

// Relative Frobenius error of the horizontal 2x2 blocks, each normalised to det 1 (DESIGN.md
// "Scale gauge").
double SoftIronError(const Eigen::Matrix3d& est, const Eigen::Matrix3d& truth) {
  Eigen::Matrix2d a = est.topLeftCorner<2, 2>(), b = truth.topLeftCorner<2, 2>();
  a /= std::sqrt(std::abs(a.determinant()));
  b /= std::sqrt(std::abs(b.determinant()));
  return (a - b).norm() / b.norm();
}

TEST(FitEllipseTest, RecoversKnownEllipse) {
  const Eigen::Vector2d c(0.21, -0.13);
  const double a = 0.26, b = 0.19, tilt = 30 * kDeg;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.001);
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 2000; ++k) {
    double th = 2 * kPi * 4.3 * k / 2000;
    Eigen::Vector2d p(a * std::cos(th), b * std::sin(th));
    Eigen::Matrix2d r;
    r << std::cos(tilt), -std::sin(tilt), std::sin(tilt), std::cos(tilt);
    pts.push_back(c + r * p + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  EllipseFit fit;
  ASSERT_TRUE(FitEllipse(pts, &fit));
  EXPECT_NEAR(fit.centre_gauss.x(), c.x(), 5e-4);
  EXPECT_NEAR(fit.centre_gauss.y(), c.y(), 5e-4);
  EXPECT_NEAR(fit.semi_major_gauss, a, 1e-3);
  EXPECT_NEAR(fit.semi_minor_gauss, b, 1e-3);
  EXPECT_NEAR(fit.tilt_rad, tilt, 0.01);
  EXPECT_NEAR(fit.field_gauss, std::sqrt(a * b), 1e-3);
  EXPECT_NEAR(fit.soft_iron.determinant(), 1.0, 1e-9);
  EXPECT_NEAR(fit.residual_rms_gauss, 0.001, 5e-4);
  EXPECT_NEAR(fit.heading_sweep_turns, 4.3, 0.05);
}

TEST(FitEllipseTest, RejectsPointsOnALine) {
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 100; ++k) pts.emplace_back(0.01 * k, 0.02 * k);
  EllipseFit fit;
  EXPECT_FALSE(FitEllipse(pts, &fit));
}

TEST(FitEllipsoidTest, RecoversFullEllipsoidAndFlagsFlatData) {
  const Eigen::Vector3d c(0.3, -0.2, 0.1);
  Eigen::Matrix3d m;  // maps unit sphere to the ellipsoid (symmetric)
  m << 0.5, 0.03, 0.02, 0.03, 0.42, -0.01, 0.02, -0.01, 0.47;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0, 1);
  std::vector<Eigen::Vector3d> sphere, flat;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d u(n(rng), n(rng), n(rng));
    sphere.push_back(c + m * u.normalized());
    double th = 0.01 * k;
    flat.push_back(c + m * Eigen::Vector3d(std::cos(th), std::sin(th), 0.4) +
                   Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-4);
  }
  EllipsoidFit fit;
  FitEllipsoid(sphere, &fit);
  ASSERT_TRUE(fit.valid);
  EXPECT_TRUE(fit.well_conditioned);
  EXPECT_LT((fit.centre_gauss - c).norm(), 1e-6);
  Eigen::Matrix3d s_true = m.inverse();
  s_true /= std::cbrt(s_true.determinant());
  EXPECT_LT((fit.soft_iron - s_true).norm(), 1e-6);
  EXPECT_LT(fit.residual_rms_gauss, 1e-9);
  FitEllipsoid(flat, &fit);
  EXPECT_FALSE(fit.well_conditioned);
}

TEST(DipoleInclinationTest, BostonIsAboutSixtySixDegrees) {
  double inc = DipoleInclinationDeg(42.337, -71.09);
  EXPECT_GT(inc, 63);
  EXPECT_LT(inc, 71);
  EXPECT_LT(DipoleInclinationDeg(-42.0, 147.0), -50);  // Tasmania: upward field
}

struct Circles {
  Drive drive;
  Calibration truth;
  double inclination_deg = 66;
};

// straight_s of straight driving, then `turns` circles at `rate`, then straight again.
Circles MakeCircles(double turns, double rate, double pitch_deg, double field_gauss, uint64_t seed,
                    double straight_s = 20) {
  Circles c;
  c.truth.hard_iron_gauss = Eigen::Vector3d(0.32, -0.18, 0.12);
  c.truth.soft_iron << 1.07, 0.06, 0, 0.06, 0.94, 0, 0, 0, 1;
  const double b_h = field_gauss, b_v = field_gauss * std::tan(c.inclination_deg * kDeg);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  const double dt = 0.025, circle_s = turns * 2 * kPi / std::abs(rate);
  double psi = 1.0;
  for (int k = 0; k * dt < circle_s + 2 * straight_s; ++k) {
    double t = k * dt;
    bool circling = t >= straight_s && t < straight_s + circle_s;
    double w = circling ? rate : 0.0;
    ImuSample s;
    s.t_s = 1.7e9 + t + 0.003 * n(rng);  // jittered stamps
    s.roll_rad = (circling ? 2.0 : 0.0) * kDeg + 0.002 * n(rng);
    s.pitch_rad = pitch_deg * kDeg + 0.002 * n(rng);
    s.yaw_rad = psi;
    // Turning about the vertical: the rate is along the body-frame vertical.
    s.gyro_rad_s = LevelRotation(s.roll_rad, s.pitch_rad).transpose() * Eigen::Vector3d(0, 0, w) +
                   Eigen::Vector3d(0, 0, 0.003 * n(rng));
    s.accel_m_s2 = Eigen::Vector3d(0, 0, -9.81);
    Eigen::Vector3d level(b_h * std::cos(psi), -b_h * std::sin(psi), b_v);
    Eigen::Vector3d body = LevelRotation(s.roll_rad, s.pitch_rad).transpose() * level;
    s.mag_gauss = c.truth.hard_iron_gauss + c.truth.soft_iron.inverse() * body +
                  Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.002;
    c.drive.imu.push_back(s);
    psi += w * dt;
  }
  return c;
}

TEST(CalibrateMagnetometerTest, FindsCirclesAndRecoversHardAndSoftIron) {
  for (double pitch : {0.0, 5.7}) {
    Circles c = MakeCircles(4.5, 0.35, pitch, 0.18, 11);
    CalibrationOptions opt;
    opt.inclination_deg = c.inclination_deg;
    MagCalibrationResult r;
    Status st = CalibrateMagnetometer(c.drive, opt, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_NEAR(r.circles.t_begin_s - 1.7e9, 20.0, 2.0);
    EXPECT_NEAR(r.circles.gyro_sweep_rad / (2 * kPi), 4.5, 0.2);
    EXPECT_NEAR(r.mean_pitch_rad / kDeg, pitch, 0.1);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(r.calibration.hard_iron_gauss[i], c.truth.hard_iron_gauss[i], 0.005)
          << "axis " << i << " pitch " << pitch;
    EXPECT_LT(SoftIronError(r.calibration.soft_iron, c.truth.soft_iron), 0.02);
    EXPECT_NEAR(r.ellipse.field_gauss, 0.18, 0.01);
    EXPECT_LT(r.ellipse.residual_rel, 0.05);
    // Bootstrap sigma: small, positive, and the truth within a few sigma.
    // The assumed dip's uncertainty reaches b_x (b_y) through the pitch (roll) of the circles.
    EXPECT_GT(r.sigma.hard_iron_gauss[2], 0.03);
    if (pitch > 1) {
      EXPECT_GT(r.sigma.hard_iron_gauss[0], 0.005);
    }
    MagCalibrationResult known_dip;
    opt.inclination_sigma_deg = 0;
    ASSERT_TRUE(CalibrateMagnetometer(c.drive, opt, &known_dip).ok());
    for (int i = 0; i < 3; ++i) {
      EXPECT_GT(known_dip.sigma.hard_iron_gauss[i], 0.0);
      EXPECT_LT(known_dip.sigma.hard_iron_gauss[i], 0.002) << i;
    }
    EXPECT_FALSE(r.ellipsoid.well_conditioned);
    // Applied, the calibration levels the heading error to the noise.
    double worst = 0;
    for (size_t k = r.circles.begin; k < r.circles.end; ++k) {
      const ImuSample& s = c.drive.imu[k];
      double h = MagneticHeading(s.mag_gauss, s.roll_rad, s.pitch_rad, r.calibration);
      worst = std::max(worst, std::abs(WrapAngle(h - s.yaw_rad)));
    }
    EXPECT_LT(worst / kDeg, 3.0) << "pitch " << pitch;
  }
}

TEST(CalibrateMagnetometerTest, WholeFileOfCircles) {
  Circles c = MakeCircles(5, -0.4, 0.0, 0.2, 4, 0.0);
  CalibrationOptions opt;
  MagCalibrationResult r;
  Status st = CalibrateMagnetometer(c.drive, opt, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_LT(r.circles.begin, 100u);
  EXPECT_GT(r.circles.end, c.drive.imu.size() - 100);
  EXPECT_NEAR(r.calibration.hard_iron_gauss.x(), c.truth.hard_iron_gauss.x(), 0.005);
  EXPECT_NEAR(r.calibration.hard_iron_gauss.y(), c.truth.hard_iron_gauss.y(), 0.005);
}

// Level, noise-free circles with a soft iron that couples horizontal and vertical (S_xz, S_yz):
// raw_xy = b_xy + (S^-1)_hh h(psi) + (S^-1)_hz B_z, so the circle's centre is b_xy + (S^-1)_hz
// B_z -- a constant offset that level circles cannot tell from hard iron. The calibration must
// return exactly that effective centre, the exact horizontal soft iron, and say what it did.
TEST(CalibrateMagnetometerTest, CouplingGivesTheEffectiveLevelCentre) {
  Calibration truth;
  truth.hard_iron_gauss = Eigen::Vector3d(0.16, 0.08, -0.22);
  truth.soft_iron << 1.04, 0.03, 0.04, 0.03, 0.95, -0.05, 0.04, -0.05, 1.01;
  const Eigen::Matrix3d m_inv = truth.soft_iron.inverse();
  const double b_h = 0.2, b_z = 0.45, dt = 0.025, rate = 0.3;
  Drive drive;
  double psi = 0.3;
  for (int k = 0; k * dt < 110; ++k) {
    double t = k * dt;
    double w = t >= 10 && t < 100 ? rate : 0.0;  // 4.3 turns
    ImuSample s;
    s.t_s = 1.7e9 + t;
    s.roll_rad = s.pitch_rad = 0;
    s.yaw_rad = psi;
    s.gyro_rad_s = Eigen::Vector3d(0, 0, w);
    s.accel_m_s2 = Eigen::Vector3d(0, 0, -9.81);
    s.mag_gauss = truth.hard_iron_gauss +
                  m_inv * Eigen::Vector3d(b_h * std::cos(psi), -b_h * std::sin(psi), b_z);
    drive.imu.push_back(s);
    psi += w * dt;
  }
  CalibrationOptions opt;
  opt.inclination_deg = std::atan2(b_z, b_h) / kDeg;
  opt.bootstrap_samples = 0;
  MagCalibrationResult r;
  ASSERT_TRUE(CalibrateMagnetometer(drive, opt, &r).ok());
  const Eigen::Vector2d effective = truth.hard_iron_gauss.head<2>() + m_inv.block<2, 1>(0, 2) * b_z;
  // The coupling's share here is 0.02 G: far above the tolerance, so the test separates the two.
  ASSERT_GT((effective - truth.hard_iron_gauss.head<2>()).norm(), 0.02);
  EXPECT_LT((r.calibration.hard_iron_gauss.head<2>() - effective).cwiseAbs().maxCoeff(), 2e-4);
  // The horizontal block: corrected_xy = S_hh (raw_xy - effective) gives the field's circle
  // when S_hh is the inverse of (S^-1)_hh, up to the scale gauge.
  Eigen::Matrix3d expect = Eigen::Matrix3d::Identity();
  expect.topLeftCorner<2, 2>() = m_inv.topLeftCorner<2, 2>().inverse();
  EXPECT_LT(SoftIronError(r.calibration.soft_iron, expect), 1e-3);
  // Applied on level ground, the heading is exact.
  double worst = 0;
  for (const ImuSample& s : drive.imu)
    worst = std::max(
        worst, std::abs(WrapAngle(MagneticHeading(s.mag_gauss, 0, 0, r.calibration) - s.yaw_rad)));
  EXPECT_LT(worst / kDeg, 0.05);
  bool said = false;
  for (const std::string& n : r.notes)
    said = said || n.find("not observable from level circles") != std::string::npos;
  EXPECT_TRUE(said);
}

// The simulator's drive (circles part only, to keep it fast), six consecutive seeds, against the
// truth b. The VN-100's roll/pitch carries its accelerometer's x/y bias over g, which would leak
// the vertical field into the centre (B_z x bias, 0.0024 / 0.0015 G for the default 0.05 /
// -0.03 m/s^2); shifting it to the gyro (EstimateTiltCorrection) removes that. The default soft
// iron has no horizontal-vertical coupling (simulator.h). The rest of the error is the roadside
// field (mag_environment_gauss), 0.0025 G RMS per axis, and the VN-100's pitch response to the
// acceleration into the circles (ahrs_pitch_per_accel_deg), which moves the y centre by -0.0012 G
// on average over these seeds (worst axis 0.0056 G, at 1.8 bootstrap sigma): inside 3 sigma.
TEST(CalibrateMagnetometerTest, SimulatedCirclesSixSeeds) {
  double worst = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.duration_s = 180;  // the circles end at 150 s
    SimulatedDrive sim = Simulate(o);
    CalibrationOptions copt;
    copt.bootstrap_samples = 20;
    copt.inclination_deg = o.inclination_deg;
    MagCalibrationResult r;
    Status st = CalibrateMagnetometer(sim.drive, copt, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_NEAR(r.circles.gyro_sweep_rad / (2 * kPi), o.circles, 0.1);
    const Eigen::Vector2d dt =
        (r.calibration.hard_iron_gauss - sim.calibration.hard_iron_gauss).head<2>();
    const double ds = SoftIronError(r.calibration.soft_iron, sim.calibration.soft_iron);
    std::printf(
        "seed %d: hard iron xy vs truth b %.4f %.4f G; bootstrap sigma %.4f %.4f; soft "
        "iron %.2f%%\n",
        int(seed), dt.x(), dt.y(), r.sigma.hard_iron_gauss.x(), r.sigma.hard_iron_gauss.y(),
        100 * ds);
    EXPECT_LT(dt.cwiseAbs().maxCoeff(), 0.006) << "seed " << seed;
    for (int i = 0; i < 2; ++i)
      EXPECT_LT(std::abs(dt[i]), 3 * r.sigma.hard_iron_gauss[i])
          << "seed " << seed << " axis " << i;
    EXPECT_LT(ds, 0.02) << "seed " << seed;
    worst = std::max(worst, dt.cwiseAbs().maxCoeff());
  }
  std::printf("worst hard iron xy error: %.4f G vs truth b\n", worst);
}

// A drive of left and right turns with a rolling, pitching body: the IMU reports its roll/pitch
// off by a constant (its accelerometer's bias) while the gyro measures the true body rates. The
// shift back is recovered, with noise on both; turns of a single rate cannot separate the shift
// from the gyro bias, and no shift is applied.
TEST(TiltCorrectionTest, RecoversAConstantAttitudeBiasFromTheGyro) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  const double bias_roll = 0.004, bias_pitch = -0.006;  // rad, in the reported attitude
  auto make = [&](bool varied) {
    std::vector<ImuSample> imu;
    const double dt = 0.025;
    for (int k = 0; k * dt < 600; ++k) {
      const double t = k * dt;
      const double yaw_rate = varied ? 0.3 * std::sin(t / 7.0) : 0.3;
      // Body roll with the lateral acceleration, pitch from the road, with their rates.
      const double roll = 0.02 * std::sin(t / 7.0) + 0.01,
                   roll_rate = 0.02 / 7.0 * std::cos(t / 7.0);
      const double pitch = 0.03 * std::sin(t / 23.0), pitch_rate = 0.03 / 23.0 * std::cos(t / 23.0);
      ImuSample s;
      s.t_s = 1.7e9 + t;
      // Body rates from the Euler rates (ZYX).
      s.gyro_rad_s = Eigen::Vector3d(
          roll_rate - yaw_rate * std::sin(pitch),
          pitch_rate * std::cos(roll) + yaw_rate * std::sin(roll) * std::cos(pitch),
          yaw_rate * std::cos(roll) * std::cos(pitch) - pitch_rate * std::sin(roll));
      s.gyro_rad_s += Eigen::Vector3d(0.0008, -0.0006, 0.0015) +
                      0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      s.roll_rad = roll + bias_roll + 0.0009 * n(rng);
      s.pitch_rad = pitch + bias_pitch + 0.0009 * n(rng);
      s.yaw_rad = 0;
      s.accel_m_s2 = Eigen::Vector3d(0, 0, -9.81);
      imu.push_back(s);
    }
    return imu;
  };
  const TiltCorrection c = EstimateTiltCorrection(make(true));
  ASSERT_TRUE(c.applied) << c.note;
  EXPECT_NEAR(c.roll_rad, -bias_roll, 0.02 * kDeg) << c.note;
  EXPECT_NEAR(c.pitch_rad, -bias_pitch, 0.02 * kDeg) << c.note;
  EXPECT_LT(c.sigma_pitch_rad, 0.02 * kDeg);
  double roll, pitch;
  ImuSample s;
  s.roll_rad = 0.1;
  s.pitch_rad = 0.2;
  SampleTilt(s, c, &roll, &pitch);
  EXPECT_DOUBLE_EQ(roll, 0.1 + c.roll_rad);
  EXPECT_DOUBLE_EQ(pitch, 0.2 + c.pitch_rad);

  const TiltCorrection one_rate = EstimateTiltCorrection(make(false));
  EXPECT_FALSE(one_rate.applied);
  EXPECT_EQ(one_rate.roll_rad, 0.0);
  EXPECT_NE(one_rate.note.find("too uncertain"), std::string::npos) << one_rate.note;
}

// Noise-free circles, the VN-100 levelling with its (biased) accelerometer: levelled by its
// roll/pitch the centre is off by the leak B_z x bias; levelled by the gyro it is not.
TEST(CalibrateMagnetometerTest, GyroLevellingRemovesTheAccelerometerTiltLeak) {
  SimulatorOptions o = NoiseFreeOptions(SimulatorOptions());
  o.duration_s = 180;
  o.ahrs_tilt_from_accel = true;
  o.ahrs_pitch_per_accel_deg = 0;  // the leak of the tilt's bias alone
  o.accel_bias_x_m_s2 = 0.1;       // 0.58 deg of VN-100 pitch: 0.0048 G through B_z
  o.accel_bias_y_m_s2 = -0.1;      // and of roll
  SimulatedDrive sim = Simulate(o);
  CalibrationOptions copt;
  copt.bootstrap_samples = 0;
  copt.inclination_deg = o.inclination_deg;
  MagCalibrationResult by_imu, by_gyro;
  copt.level_from_gyro = false;
  ASSERT_TRUE(CalibrateMagnetometer(sim.drive, copt, &by_imu).ok());
  copt.level_from_gyro = true;
  ASSERT_TRUE(CalibrateMagnetometer(sim.drive, copt, &by_gyro).ok());
  const Eigen::Vector3d& b = sim.calibration.hard_iron_gauss;
  EXPECT_GT(std::abs(by_imu.calibration.hard_iron_gauss.x() - b.x()), 0.004);
  EXPECT_GT(std::abs(by_imu.calibration.hard_iron_gauss.y() - b.y()), 0.004);
  EXPECT_LT((by_gyro.calibration.hard_iron_gauss - b).head<2>().cwiseAbs().maxCoeff(), 6e-4);
  bool said = false;
  for (const std::string& n : by_gyro.notes)
    said =
        said || n.find("levelled by the gyro: the IMU's roll/pitch shifted") != std::string::npos;
  EXPECT_TRUE(said);
}

// Noise-free simulated circles: with every random source off the calibration is exact, so the
// circle detection window, the tilt compensation and the fit add no error of their own. (Levelled
// by the gyro the error is 4e-4 G: its mean direction over the circles weights the roll by the
// turn rate.)
TEST(CalibrateMagnetometerTest, NoiseFreeSimulatedCirclesAreExact) {
  SimulatorOptions o = NoiseFreeOptions(SimulatorOptions());
  o.duration_s = 180;
  o.ahrs_tilt_from_accel = false;  // the VN-100's roll/pitch exact
  o.ahrs_pitch_per_accel_deg = 0;
  SimulatedDrive sim = Simulate(o);
  CalibrationOptions copt;
  copt.level_from_gyro = false;
  copt.bootstrap_samples = 0;
  copt.inclination_deg = o.inclination_deg;
  MagCalibrationResult r;
  ASSERT_TRUE(CalibrateMagnetometer(sim.drive, copt, &r).ok());
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(r.calibration.hard_iron_gauss[i], sim.calibration.hard_iron_gauss[i], 1e-4) << i;
  EXPECT_LT(SoftIronError(r.calibration.soft_iron, sim.calibration.soft_iron), 1e-3);
}

TEST(CalibrateMagnetometerTest, ClearErrors) {
  MagCalibrationResult r;
  CalibrationOptions opt;
  Circles half = MakeCircles(0.6, 0.35, 0.0, 0.2, 1);
  Status st = CalibrateMagnetometer(half.drive, opt, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("0.6"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("turns"), std::string::npos) << st.message();

  Circles tesla = MakeCircles(4, 0.35, 0.0, 0.2, 1);
  for (auto& s : tesla.drive.imu) s.mag_gauss *= 1e-4;  // tesla read as gauss
  st = CalibrateMagnetometer(tesla.drive, opt, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("not the Earth's"), std::string::npos) << st.message();

  Drive empty;
  EXPECT_FALSE(CalibrateMagnetometer(empty, opt, &r).ok());
}

// A driver left at 1 Hz (every 40th sample of the 40 Hz circles): 20 deg between samples. The
// turns are counted by holding each sample's rate to the next, by the gyro and by the yaw, and
// the calibration is the 40 Hz one within its noise.
TEST(FindCirclesTest, CountsTheTurnsOfAOneHertzImu) {
  const Circles c = MakeCircles(4.5, 0.35, 0.0, 0.18, 11);
  CalibrationOptions opt;
  opt.inclination_deg = c.inclination_deg;
  opt.bootstrap_samples = 20;
  const Drive slow = testing::KeepEveryNthImuSample(c.drive, 40);
  MagCalibrationResult fast_r, slow_r;
  ASSERT_TRUE(CalibrateMagnetometer(c.drive, opt, &fast_r).ok());
  const Status st = CalibrateMagnetometer(slow, opt, &slow_r);
  ASSERT_TRUE(st.ok()) << st.message();
  const double turns = fast_r.circles.gyro_sweep_rad / (2 * kPi);
  EXPECT_NEAR(slow_r.circles.gyro_sweep_rad / (2 * kPi), turns, 0.1 * turns);
  EXPECT_NEAR(slow_r.circles.yaw_sweep_rad / (2 * kPi), turns, 0.1 * turns);
  EXPECT_NEAR(slow_r.ellipse.heading_sweep_turns, fast_r.ellipse.heading_sweep_turns, 0.1 * turns);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(slow_r.calibration.hard_iron_gauss[i], c.truth.hard_iron_gauss[i], 0.01) << i;
}

// At 1 Hz a yaw step can pass half a turn (here 3.5 rad/s, 200 deg a step): a yaw difference
// wrapped to +-180 deg would count it backwards; unwrapped about the gyro's step it is not.
TEST(FindCirclesTest, YawStepsBeyondHalfATurnAreUnwrappedByTheGyro) {
  std::vector<ImuSample> imu;
  const double rate = 3.5;
  for (int k = 0; k < 60; ++k) {
    ImuSample s;
    s.t_s = 1.7e9 + k;
    s.gyro_rad_s = Eigen::Vector3d(0, 0, rate);
    s.yaw_rad = std::remainder(rate * k, 2 * kPi);
    imu.push_back(s);
  }
  CirclesSegment seg;
  ASSERT_TRUE(FindCircles(imu, CalibrationOptions(), &seg).ok());
  EXPECT_NEAR(seg.yaw_sweep_rad, seg.gyro_sweep_rad, 1e-9);
  EXPECT_GT(seg.gyro_sweep_rad, 50 * rate);
}

}  // namespace
}  // namespace navfuse
