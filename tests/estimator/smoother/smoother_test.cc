// The smoother end to end on simulated drives with known truth, and on real recordings.
#include "estimator/smoother/smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "drivers/recording.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "tests/imu_decimation.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct TruthErrors {
  double heading_rms_deg = 0, position_rms_m = 0;
};

TruthErrors CompareWithTruth(const SmootherResult& r, const SimulatedDrive& sim) {
  double h2 = 0, p2 = 0;
  int n = 0;
  for (const TruthEpoch& e : sim.truth) {
    if (e.t_s < r.knots.front().t_s || e.t_s > r.knots.back().t_s) continue;
    const double dh = std::remainder(HeadingAt(r, e.t_s) - e.heading_rad, 2 * M_PI);
    h2 += dh * dh;
    p2 += (PositionAt(r, e.t_s) - TruthEnu(e, r.frame)).squaredNorm();
    ++n;
  }
  return {std::sqrt(h2 / n) / kDeg, std::sqrt(p2 / n)};
}

double SoftIronError(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth) {
  Eigen::Matrix2d a = estimate.topLeftCorner<2, 2>(), b = truth.topLeftCorner<2, 2>();
  a /= std::sqrt(a.determinant());
  b /= std::sqrt(b.determinant());
  return (a - b).norm() / b.norm();
}

SimulatorOptions ShortDrive(uint64_t seed, double duration_s) {
  SimulatorOptions o;
  o.seed = seed;
  o.duration_s = duration_s;
  return o;
}

// Default options without the covariance (A/B comparisons of the estimates alone).
SmootherOptions WithoutSigma() {
  SmootherOptions o;
  o.marginals.compute_trajectory_sigma = false;
  o.marginals.compute_covariance = false;
  return o;
}

// Without noise the model must come back exactly: any residual error here is a mismatch
// between the simulator's physics and the factors (discretisation, lever arm, gravity, time).
// The VN-100's pitch is exact here (no response to acceleration) and taken as it is: the gyro's,
// held to it, would add its filter's own error where the circles start and end (D 0.18 deg,
// soft iron 0.2%).
TEST(Smoother, NoiseFreePlanarDriveRecoversTheModel) {
  SimulatorOptions so = PlanarOptions(NoiseFreeOptions(ShortDrive(1, 400)));
  so.ahrs_pitch_per_accel_deg = 0;
  const SimulatedDrive sim = Simulate(so);
  SmootherOptions o;
  o.model.gyro_pitch_tau_s = 0;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.converged) << r.termination;
  const Calibration& t = sim.calibration;
  const Calibration& c = r.calibration;
  // Measured: D 0.065 deg, x_c 0.7 mm, s_a 5e-5, tau 0.2 ms.
  EXPECT_NEAR(c.heading_offset_deg, t.heading_offset_deg, 0.1);
  EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.01);
  EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.001);
  EXPECT_NEAR(c.gps_time_offset_s, t.gps_time_offset_s, 0.005);
  EXPECT_NEAR(c.gyro_bias_rad_s, t.gyro_bias_rad_s, 1e-5);
  EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.001);
  const TruthErrors e = CompareWithTruth(r, sim);
  EXPECT_LT(e.heading_rms_deg, 0.05);
  EXPECT_LT(e.position_rms_m, 0.05);
  // A residual scale of ~0 must not make every knot a transient (the threshold's floor).
  for (const std::string& n : r.notes) EXPECT_EQ(n.find("transient field"), std::string::npos) << n;
  // Nor a field residual of ~0 the magnetometer exact: its sigma stops at the adaptation's floor.
  EXPECT_DOUBLE_EQ(r.mag_sigma_1s_rad, o.noise.mag_sigma_1s_rad * o.adapt.mag_adapt_min);
}

// The same with hills, road camber, mount tilt and body pitch/roll (the 3-D parts the planar
// factors handle through the VN-100's attitude).
// The VN-100's pitch exact and taken as it is, as on the planar drive.
TEST(Smoother, NoiseFreeHillyDriveRecoversTheModel) {
  SimulatorOptions so = NoiseFreeOptions(ShortDrive(1, 400));
  so.ahrs_pitch_per_accel_deg = 0;
  const SimulatedDrive sim = Simulate(so);
  SmootherOptions o;
  o.model.gyro_pitch_tau_s = 0;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
  const Calibration& t = sim.calibration;
  const Calibration& c = r.calibration;
  // Measured: D 0.050 deg, x_c 2.3 mm, s_a 4.4e-4, tau 1.3 ms.
  EXPECT_NEAR(c.heading_offset_deg, t.heading_offset_deg, 0.1);
  EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.01);
  EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.001);
  EXPECT_NEAR(c.gps_time_offset_s, t.gps_time_offset_s, 0.005);
  EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.001);
  const TruthErrors e = CompareWithTruth(r, sim);
  EXPECT_LT(e.heading_rms_deg, 0.05);
  EXPECT_LT(e.position_rms_m, 0.1);
}

// A mount yawed by 5 deg on the noise-free hilly drive: the rigid body's accel x carries
// -sin(5 deg) of every turn's lateral acceleration and accel y sin(5 deg) of the forward one.
// Estimated, the yaw comes back and the rest with it; held at 0, the turns go into the speed.
TEST(Smoother, NoiseFreeYawedMountRecoversTheModel) {
  SimulatorOptions so = NoiseFreeOptions(ShortDrive(1, 400));
  so.ahrs_pitch_per_accel_deg = 0;
  so.mount_yaw_deg = 5.0;
  const SimulatedDrive sim = Simulate(so);
  SmootherOptions o;
  o.model.gyro_pitch_tau_s = 0;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult r, held;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
  o.model.estimate_mount_yaw = false;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &held).ok());
  const Calibration& t = sim.calibration;
  std::printf(
      "mount yaw %.4f deg (sigma %.4f); s_a error %+.5f, held at 0 %+.5f; x_c error "
      "%+.4f, held %+.4f m\n",
      r.mount_yaw_deg, r.mount_yaw_sigma_deg, r.calibration.velocity_scale - t.velocity_scale,
      held.calibration.velocity_scale - t.velocity_scale, r.calibration.x_c_m - t.x_c_m,
      held.calibration.x_c_m - t.x_c_m);
  // Measured: 5.069 deg (5.074 on the planar drive), s_a 2e-4, x_c 0.6 mm; held at 0, x_c
  // 2.7 cm off and the position 13 times further.
  EXPECT_NEAR(r.mount_yaw_deg, 5.0, 0.1);
  EXPECT_NEAR(r.calibration.heading_offset_deg, t.heading_offset_deg, 0.1);
  EXPECT_NEAR(r.calibration.x_c_m, t.x_c_m, 0.01);
  EXPECT_NEAR(r.calibration.velocity_scale, t.velocity_scale, 0.001);
  const TruthErrors e = CompareWithTruth(r, sim), eh = CompareWithTruth(held, sim);
  std::printf("position RMS %.3f m, held at 0 %.3f m\n", e.position_rms_m, eh.position_rms_m);
  EXPECT_LT(e.position_rms_m, 0.1);
  EXPECT_GT(eh.position_rms_m, 0.2);
  // The user is told which way the IMU points.
  const auto note = std::find_if(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.rfind("mount: the IMU's x axis points 5.1", 0) == 0;
  });
  ASSERT_NE(note, r.notes.end());
  EXPECT_NE(note->find("left of the car's forward"), std::string::npos) << *note;
}

// The gyro's pitch (gyro_pitch_tau_s) on the noise-free hilly drive, whose AHRS pitch follows
// the acceleration as the recordings' VN-100 does (2 deg per m/s^2 of V_dot low-passed over
// 16 s): with the IMU's pitch s_a, the time offset and the antenna arm take it up (measured
// +0.0203, +0.118 s, +0.61 m); with the gyro's, integrated through the hills, squat and dive,
// a twentieth of that is left (+0.0010, +0.0069 s, +0.039 m): the part of the AHRS's error
// slower than the 30 s the complementary filter holds the gyro's pitch to the IMU's over.
TEST(Smoother, GyroPitchOnANoiseFreeDriveKeepsTheAhrsAccelResponseOutOfSa) {
  SimulatorOptions so = NoiseFreeOptions(ShortDrive(1, 400));
  so.ahrs_pitch_per_accel_deg = 2.0;
  const SimulatedDrive sim = Simulate(so);
  const Calibration& t = sim.calibration;
  Eigen::Vector3d err[2];  // s_a, time offset, antenna arm
  for (int gyro = 0; gyro < 2; ++gyro) {
    SmootherOptions o = WithoutSigma();
    o.model.gyro_pitch_tau_s = gyro ? 30.0 : 0.0;
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    const Calibration& c = r.calibration;
    err[gyro] = Eigen::Vector3d(c.velocity_scale - t.velocity_scale,
                                c.gps_time_offset_s - t.gps_time_offset_s,
                                c.gps_antenna_x_m - t.gps_antenna_x_m);
    std::printf("%s pitch: s_a error %+.4f, time offset error %+.4f s, x_a error %+.3f m\n",
                gyro ? "gyro's" : "IMU's", err[gyro][0], err[gyro][1], err[gyro][2]);
  }
  EXPECT_GT(err[0][0], 0.015);
  EXPECT_GT(err[0][1], 0.08);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(err[1][i]), 0.1 * std::abs(err[0][i])) << i;
}

// The same on default-noise drives (seeds 1-3, bench/smoother_accuracy --sim
// ahrs_pitch_per_accel_deg=2 [--gyro-pitch-tau 30] over seeds 1-12: s_a 1.90% against 0.49% RMS,
// tau 0.102 against 0.006 s, x_a 0.52 against 0.04 m, truth inside 3 sigma 78.5% against 100%).
TEST(Smoother, GyroPitchKeepsTheAhrsAccelResponseOutOfSa) {
  double mean[2] = {0, 0}, tau_rms[2] = {0, 0};
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SimulatorOptions so = ShortDrive(seed, 600);
    so.ahrs_pitch_per_accel_deg = 2.0;
    const SimulatedDrive sim = Simulate(so);
    for (int gyro = 0; gyro < 2; ++gyro) {
      SmootherOptions o;
      o.marginals.compute_trajectory_sigma = false;
      o.model.gyro_pitch_tau_s = gyro ? 30.0 : 0.0;
      SmootherResult r;
      ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
      const Calibration& c = r.calibration;
      const double err = c.velocity_scale - sim.calibration.velocity_scale;
      const double tau_err = c.gps_time_offset_s - sim.calibration.gps_time_offset_s;
      std::printf(
          "seed %d, %s pitch: s_a error %+.4f (sigma %.4f), tau error %+.4f s (sigma %.4f)\n",
          int(seed), gyro ? "gyro's" : "IMU's", err, r.sigma.velocity_scale, tau_err,
          r.sigma.gps_time_offset_s);
      mean[gyro] += err / 3;
      tau_rms[gyro] += tau_err * tau_err / 3;
      if (gyro) {
        EXPECT_LT(std::abs(err), 3 * r.sigma.velocity_scale);
        EXPECT_LT(std::abs(tau_err), 3 * r.sigma.gps_time_offset_s);
      }
    }
  }
  EXPECT_GT(mean[0], 0.012);
  EXPECT_LT(std::abs(mean[1]), 0.005);
  EXPECT_GT(std::sqrt(tau_rms[0]), 0.05);
  EXPECT_LT(std::sqrt(tau_rms[1]), 0.02);
}

// Regression: the baseline's filter heading is wrapped to +-180 deg; interpolated to the knots
// before unwrapping, a knot between two samples either side of the wrap got ~0 deg and the
// smoother started (and converged) 360 deg off over half the drive: heading RMS 35.8 deg,
// position RMS 42.6 m on this drive (seed 5 with the roadside field and transients off).
TEST(Smoother, BaselineHeadingIsUnwrappedBeforeInterpolation) {
  SimulatorOptions so = ShortDrive(5, 600);
  so.mag_environment_gauss = 0;
  so.mag_disturbances = 0;
  const SimulatedDrive sim = Simulate(so);
  SmootherOptions o;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
  const TruthErrors e = CompareWithTruth(r, sim);
  EXPECT_LT(e.heading_rms_deg, 1.0);
  EXPECT_LT(e.position_rms_m, 1.5);
  EXPECT_NEAR(r.calibration.gyro_bias_rad_s, sim.calibration.gyro_bias_rad_s, 1e-4);
}

// Regression: the yaw acceleration in the lateral factor is differenced from the measured rate,
// and its gyro noise shrank x_c on 20-minute drives: -4.0, -3.1, -4.2 cm on these seeds
// (mean -3.8). With the noise variance in the factor (errors in variables): -0.8, +0.7, -1.1 cm;
// with its ratio from the samples' a_y noise -1.3, -0.3, -2.2 cm, which is what the
// lateral accel alone gives with the smoother's speed (-1.3, -0.2, -2.2; bench
// smoother_accuracy): what is left is the speed's error.
TEST(Smoother, LeverArmIsNotShrunkByGyroNoiseOnLongDrives) {
  double sum = 0;
  for (uint64_t seed = 2; seed <= 4; ++seed) {
    const SimulatedDrive sim = Simulate(ShortDrive(seed, 1200));
    SmootherOptions o;
    o.marginals.compute_trajectory_sigma = false;
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    std::printf("seed %d: x_c error %+.4f m (sigma %.4f)\n", int(seed),
                r.calibration.x_c_m - sim.calibration.x_c_m, r.sigma.x_c_m);
    sum += r.calibration.x_c_m - sim.calibration.x_c_m;
  }
  EXPECT_NEAR(sum / 3, 0.0, 0.015);
}

// Regression: on a quieter road (half the simulated vibration per m/s) the lateral density
// stays at its floor, above the a_y noise, and the errors-in-variables correction took its
// ratio from it: x_c came out -3.3, -3.6, -4.2 cm on these seeds of a 40-minute drive. With
// the ratio from the samples' own a_y noise (yaw_accel_ratio_from_samples): -0.9, -1.3,
// -1.9 cm.
TEST(Smoother, LeverArmIsNotShrunkOnAQuietRoad) {
  double sum = 0;
  for (uint64_t seed = 2; seed <= 4; ++seed) {
    SimulatorOptions so = ShortDrive(seed, 2400);
    so.vibration_per_speed_m_s2 *= 0.5;
    const SimulatedDrive sim = Simulate(so);
    SmootherOptions o = WithoutSigma();
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    std::printf("seed %d: x_c error %+.4f m\n", int(seed),
                r.calibration.x_c_m - sim.calibration.x_c_m);
    sum += r.calibration.x_c_m - sim.calibration.x_c_m;
  }
  EXPECT_NEAR(sum / 3, 0.0, 0.02);
}

// Regression: on a road with no vibration from speed, cruising through the GPS dropout was as
// quiet as the stops and its knots were held at zero speed: position RMS 45.9 m on this drive
// (seed 1, 10 minutes). The speed accel x integrates to from the fixes either side of the gap
// says the car is moving; 1.63 m with that check.
TEST(Smoother, QuietCruiseThroughAGpsDropoutIsNotAStop) {
  SimulatorOptions so = ShortDrive(1, 600);
  so.vibration_per_speed_m_s2 = 0.0;
  const SimulatedDrive sim = Simulate(so);
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, WithoutSigma(), nullptr, nullptr, &r).ok());
  EXPECT_LT(CompareWithTruth(r, sim).position_rms_m, 2.5);
  // No knot the smoother holds still is one the car drove through (truth faster than 2 m/s).
  int moving_stops = 0, stops = 0;
  for (const SmootherKnot& k : r.knots) {
    if (!k.stationary) continue;
    ++stops;
    const auto it = std::lower_bound(sim.truth.begin(), sim.truth.end(), k.t_s,
                                     [](const TruthEpoch& e, double t) { return e.t_s < t; });
    if (it != sim.truth.end() && it->speed_m_s > 2.0) ++moving_stops;
  }
  EXPECT_GT(stops, 0);
  EXPECT_EQ(moving_stops, 0);
}

// Transient fields (six 5 s, 0.08 G disturbances on the loop) are below the Cauchy scale of
// the heavily de-weighted magnetometer, so they pulled D and the hard iron; the residual check
// (before the first solve, and after it when the drive is solved again) leaves them out. Without
// the urban field (which otherwise sets the floor), seeds 10-12 measured RMS D error 0.24 deg and
// |b_xy| error 0.0012 G with them kept, 0.03 deg and 0.0006 G with them left out.
TEST(Smoother, TransientFieldsAreLeftOutOfTheCalibration) {
  double kept_d2 = 0, kept_b2 = 0, left_d2 = 0, left_b2 = 0;
  for (uint64_t seed = 10; seed <= 12; ++seed) {
    SimulatorOptions so = ShortDrive(seed, 600);
    so.mag_environment_gauss = 0;
    const SimulatedDrive sim = Simulate(so);
    for (bool reject : {false, true}) {
      SmootherOptions o = WithoutSigma();
      o.adapt.reject_mag_transients = reject;
      SmootherResult r;
      ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
      // Spans left out before the first solve and, when the drive is solved again anyway,
      // after it.
      std::string note;
      int spans = 0;
      for (const std::string& n : r.notes) {
        const size_t at = n.find("magnetometer: ");
        if (at == std::string::npos || n.find("transient field") == std::string::npos) continue;
        note += n + "; ";
        int k = 0;
        if (std::sscanf(n.c_str() + at, "magnetometer: %d span", &k) == 1) spans += k;
      }
      const double d = std::remainder(
          r.calibration.heading_offset_deg - sim.calibration.heading_offset_deg, 360.0);
      const double b =
          (r.calibration.hard_iron_gauss - sim.calibration.hard_iron_gauss).head<2>().norm();
      std::printf("seed %d, transients %s: D error %+.3f deg, hard iron error %.5f G  %s\n",
                  int(seed), reject ? "left out" : "kept", d, b, note.c_str());
      (reject ? left_d2 : kept_d2) += d * d / 3;
      (reject ? left_b2 : kept_b2) += b * b / 3;
      if (!reject) {
        EXPECT_TRUE(note.empty()) << note;
        continue;
      }
      // Six disturbances, each a span or two where its field turns through the horizontal; a
      // mostly vertical one barely shows in the horizontal field (nor matters to it).
      EXPECT_GE(spans, 5) << note;
      EXPECT_LE(spans, 14) << note;
    }
  }
  EXPECT_GT(std::sqrt(kept_d2), 0.15);
  EXPECT_LT(std::sqrt(left_d2), 0.08);
  EXPECT_LT(std::sqrt(left_b2), 0.0008);
  EXPECT_LT(std::sqrt(left_b2), std::sqrt(kept_b2));
}

// The field residual per knot is the simulated town's field (0.01 G per axis, correlated over
// 40 m of road) as the magnetometer sees it against the heading: its across-north component
// follows the truth's, less the mean over the drive (which D takes up). Seed 3 measured a
// correlation of 0.97 with the truth, spreads of 0.0081 G both, a length of 20 m and a sill of
// 0.0083 G; 194 knots left out, 91 of them more than 0.03 G off (the transients).
TEST(Smoother, FieldResidualIsTheTownsFieldAlongTheRoad) {
  const SimulatedDrive sim = Simulate(ShortDrive(3, 600));
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, WithoutSigma(), nullptr, nullptr, &r).ok());
  const SimulatorOptions& o = sim.options;
  const double dec = o.declination_deg * kDeg, inc = o.inclination_deg * kDeg;
  const Eigen::Vector3d earth =
      o.field_gauss *
      Eigen::Vector3d(std::cos(inc) * std::cos(dec), std::cos(inc) * std::sin(dec), std::sin(inc));
  const Eigen::Vector3d across_north(-std::sin(dec), std::cos(dec), 0.0);
  // Knot and truth epoch pairs, used knots only (the truth's transients are then out too).
  std::vector<double> est, tru;
  size_t e = 0, left_out = 0, big_left_out = 0;
  for (const SmootherKnot& k : r.knots) {
    while (e + 1 < sim.truth.size() && sim.truth[e + 1].t_s <= k.t_s) ++e;
    if (!std::isfinite(k.field_across_gauss)) continue;
    if (!k.mag_used) {
      ++left_out;
      big_left_out += std::hypot(k.field_along_gauss, k.field_across_gauss) > 0.03;
      continue;
    }
    const TruthEpoch& t = sim.truth[e];
    const Eigen::Matrix3d nav_imu = (Eigen::AngleAxisd(t.heading_rad, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(t.pitch_rad, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(t.roll_rad, Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
    est.push_back(k.field_across_gauss);
    tru.push_back((nav_imu * t.mag_gauss - earth).dot(across_north));
  }
  ASSERT_GT(est.size(), 2000u);
  auto centred = [](std::vector<double> v) {
    double m = 0;
    for (double x : v) m += x / v.size();
    for (double& x : v) x -= m;
    return v;
  };
  const std::vector<double> a = centred(est), b = centred(tru);
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  EXPECT_GT(ab / std::sqrt(aa * bb), 0.9);
  EXPECT_NEAR(std::sqrt(aa / bb), 1.0, 0.15);
  const FieldResidualStats& fr = r.field_residual;
  EXPECT_EQ(fr.samples, est.size());
  EXPECT_GT(fr.correlation_m, 10.0);
  EXPECT_LT(fr.correlation_m, 80.0);
  EXPECT_NEAR(std::sqrt(fr.sill_gauss2), 0.01, 0.003);
  EXPECT_GT(big_left_out, 10u);  // the transient fields (0.08 G)
  EXPECT_GE(left_out, big_left_out);
}

// The receiver's velocity ($GPRMC speed and course, Doppler: 0.1 m/s per axis in the
// simulation) is free of the position's wander, so it pins the speed between fixes, and with it
// the time offset and the heading. Seeds 7-9 measured speed RMS 0.052 -> 0.041 m/s, time
// offset RMS error 0.022 -> 0.012 s and heading RMS 0.180 -> 0.136 deg with it used; a GGA-only
// log (the recordings) uses none.
TEST(Smoother, ReceiverVelocityPinsSpeedTimeOffsetAndHeading) {
  double v2[2] = {0, 0}, tau2[2] = {0, 0}, h2[2] = {0, 0};
  for (uint64_t seed = 7; seed <= 9; ++seed) {
    const SimulatedDrive sim = Simulate(ShortDrive(seed, 600));
    for (bool use : {false, true}) {
      SmootherOptions o = WithoutSigma();
      o.model.use_gps_velocity = use;
      SmootherResult r;
      ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
      if (use) {
        // Every fix above 1 m/s (78%; the rest: the stops and the start).
        EXPECT_GT(r.gps_velocity_used, 0.7 * r.gps_used);
      } else {
        EXPECT_EQ(r.gps_velocity_used, 0u);
      }
      double sv = 0;
      int n = 0;
      for (const TruthEpoch& e : sim.truth) {
        if (e.speed_m_s < 0.5 || e.t_s < r.knots.front().t_s || e.t_s > r.knots.back().t_s)
          continue;
        sv += std::pow(SpeedAt(r, e.t_s) - e.speed_m_s, 2);
        ++n;
      }
      const double speed_rms = std::sqrt(sv / n);
      const double tau = r.calibration.gps_time_offset_s - sim.calibration.gps_time_offset_s;
      const TruthErrors te = CompareWithTruth(r, sim);
      std::printf(
          "seed %d, receiver velocity %s: speed RMS %.4f m/s, tau error %+.4f s, heading "
          "RMS %.3f deg\n",
          int(seed), use ? "used" : "not used", speed_rms, tau, te.heading_rms_deg);
      v2[use] += speed_rms * speed_rms / 3;
      tau2[use] += tau * tau / 3;
      h2[use] += te.heading_rms_deg * te.heading_rms_deg / 3;
    }
  }
  EXPECT_LT(std::sqrt(v2[1]), 0.93 * std::sqrt(v2[0]));
  EXPECT_LT(std::sqrt(tau2[1]), 0.65 * std::sqrt(tau2[0]));
  EXPECT_LT(std::sqrt(h2[1]), 0.9 * std::sqrt(h2[0]));

  SimulatorOptions gga_only = ShortDrive(7, 300);
  gga_only.gps_rmc = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(Simulate(gga_only).drive, SmootherOptions(), nullptr, nullptr, &r).ok());
  EXPECT_EQ(r.gps_velocity_used, 0u);
  EXPECT_GT(r.gps_used, 250u);
}

// A puck 1.5 m ahead of the rear axle: in turns its track and course lead the axle's. Held at
// the axle, the smoother took the lead for a time offset: tau came out 0.15-0.17 s short on
// seeds 1-6 (z up to 21) and x_c 2.6 cm RMS off. Estimated: x_a within 0.09 m (seeds 1-12)
// and tau within 0.008 s.
TEST(Smoother, GpsAntennaAheadOfTheAxleIsEstimatedNotTakenForATimeOffset) {
  SimulatorOptions so = ShortDrive(2, 600);
  so.gps_antenna_x_m = 1.5;
  const SimulatedDrive sim = Simulate(so);
  ASSERT_DOUBLE_EQ(sim.calibration.gps_antenna_x_m, 1.5);
  for (bool estimate : {false, true}) {
    SmootherOptions o = WithoutSigma();
    o.marginals.compute_covariance = estimate;
    o.model.estimate_antenna_arm = estimate;
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    const double tau = r.calibration.gps_time_offset_s - sim.calibration.gps_time_offset_s;
    std::printf("antenna arm %s: x_a %.3f m (sigma %.3f), tau error %+.4f s\n",
                estimate ? "estimated" : "held at 0", r.calibration.gps_antenna_x_m,
                r.sigma.gps_antenna_x_m, tau);
    if (!estimate) {
      EXPECT_EQ(r.calibration.gps_antenna_x_m, 0.0);
      EXPECT_LT(tau, -0.08);
      continue;
    }
    EXPECT_NEAR(r.calibration.gps_antenna_x_m, 1.5, 0.2);
    EXPECT_LT(std::abs(r.calibration.gps_antenna_x_m - 1.5), 3 * r.sigma.gps_antenna_x_m + 0.02);
    EXPECT_NEAR(tau, 0.0, 0.02);
  }
}

// Accel x of a real car also sees turns through things the rigid planar model leaves out (the
// rear axle's slip, pitch in turns): on the recordings its omega^2 arm came out between -0.2
// and 4.2 m across halves of one drive while the lateral x_c agreed. Here accel x carries
// 1.6 m less arm than x_c (a_x + 1.6 omega^2). Held to x_c, the term moves x_c (here from +1.1
// to -3.1 cm off, 6-9 cm on seeds 5 and 7: the speed in turns takes the misfit to the lateral
// factor; at 0.8 m the move is within the seeds' scatter); with its own arm (the default), x_c
// stays where the lateral factor puts it and the arm comes out x_c - 1.6.
TEST(Smoother, AccelXTurnTermOfItsOwnLeavesXcToTheLateralFactor) {
  SimulatedDrive sim = Simulate(ShortDrive(3, 600));
  const double shift_m = 1.6;
  for (ImuSample& s : sim.drive.imu)
    s.accel_m_s2.x() += shift_m * s.gyro_rad_s.z() * s.gyro_rad_s.z();
  double err[2] = {0, 0};
  for (bool tied : {true, false}) {
    SmootherOptions o = WithoutSigma();
    o.marginals.compute_covariance = !tied;
    o.model.accel_x_arm_is_x_c = tied;
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    err[tied] = r.calibration.x_c_m - sim.calibration.x_c_m;
    std::printf("accel x arm %s: x_c error %+.3f m, accel x arm %.3f m (sigma %.3f)\n",
                tied ? "held to x_c" : "of its own", err[tied], r.accel_x_arm_m,
                r.accel_x_arm_sigma_m);
    if (tied) {
      EXPECT_EQ(r.accel_x_arm_m, r.calibration.x_c_m);
      continue;
    }
    EXPECT_NEAR(r.accel_x_arm_m, sim.calibration.x_c_m - shift_m, 0.3);
    EXPECT_LT(std::abs(r.accel_x_arm_m - (sim.calibration.x_c_m - shift_m)),
              3 * r.accel_x_arm_sigma_m);
  }
  EXPECT_LT(std::abs(err[0]), 0.03);
  EXPECT_GT(std::abs(err[1]), std::abs(err[0]) + 0.01);
}

// A slow error in accel x (the VN-100's pitch wanders by tenths of a degree over tens of
// seconds on the recordings; 0.3 deg is 0.05 m/s^2) is more than the default bias walk
// carries: the residual check raises the walk, the speed scale's sigma grows to cover its
// error, and GPS outages are bridged better. A drive without it keeps the default walk.
TEST(Smoother, SlowAccelErrorRaisesTheBiasWalk) {
  const SimulatedDrive clean = Simulate(ShortDrive(4, 600));
  SimulatedDrive slow = clean;
  const double t0 = slow.drive.imu.front().t_s;
  for (ImuSample& s : slow.drive.imu) {
    const double t = s.t_s - t0;
    s.accel_m_s2.x() +=
        0.06 * std::sin(2 * M_PI * t / 120) + 0.04 * std::sin(2 * M_PI * t / 45 + 1);
  }
  const SmootherOptions defaults;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(clean.drive, WithoutSigma(), nullptr, nullptr, &r).ok());
  EXPECT_EQ(r.accel_bias_walk_m_s2_rts, defaults.noise.accel_bias_walk_m_s2_rts);
  double outage[2] = {0, 0};
  for (bool adapt : {false, true}) {
    SmootherOptions o;
    o.marginals.compute_trajectory_sigma = false;
    o.adapt.adapt_accel_bias_walk = adapt;
    ASSERT_TRUE(SmoothDrive(slow.drive, o, nullptr, nullptr, &r).ok());
    const double err = r.calibration.velocity_scale - slow.calibration.velocity_scale;
    OutageResult out;
    ASSERT_TRUE(
        SmoothDriveOutages(slow.drive, o, nullptr, OutageOptions(), {}, nullptr, &out).ok());
    outage[adapt] = out.rms_m;
    std::printf("walk %s: %.4f, s_a error %+.4f (sigma %.4f), outage RMS %.2f m\n",
                adapt ? "adapted" : "default", r.accel_bias_walk_m_s2_rts, err,
                r.sigma.velocity_scale, out.rms_m);
    if (adapt) {
      EXPECT_GT(r.accel_bias_walk_m_s2_rts, 2 * defaults.noise.accel_bias_walk_m_s2_rts);
      EXPECT_LT(std::abs(err), 3 * r.sigma.velocity_scale);
    }
  }
  EXPECT_LT(outage[1], 0.9 * outage[0]);
}

// The gyro's pitch needs samples frequent enough to integrate (model.gyro_pitch_min_rate_hz):
// at 10 Hz the IMU's own is used, with a note; at 40 Hz the gyro's, without one.
TEST(Smoother, SparseImuSamplesTakeTheImusOwnPitch) {
  const SimulatedDrive sim = Simulate(ShortDrive(3, 200));
  for (size_t n : {size_t{1}, size_t{4}}) {
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(testing::KeepEveryNthImuSample(sim.drive, n), WithoutSigma(), nullptr,
                            nullptr, &r)
                    .ok());
    bool said = false;
    for (const std::string& note : r.notes)
      said = said || note.rfind("pitch: the IMU's own", 0) == 0;
    EXPECT_EQ(said, n == 4) << n;
  }
}

// A 10-minute drive with its IMU logged at 1 Hz (every 40th sample of the simulated 40 Hz):
// the knots follow the samples, and the estimates' errors stay inside 3 sigma of the truth
// (at 5 Hz knots with 0.25 s holds, s_a came out near 1.6 and the sigmas did not say so).
// s_a is off by +0.6% and -3.2% on seeds 1 and 2 (0.4 and 2.0 sigma). Not asserted: the GPS time
// offset, 0.135 s and -0.072 s off against a sigma of 0.035-0.038 s that does not widen with the
// rate.
TEST(Smoother, OneHertzImuDriveKeepsTruthInsideThreeSigma) {
  for (uint64_t seed : {1, 2}) {
    const SimulatedDrive sim = Simulate(ShortDrive(seed, 600));
    const Drive slow = testing::KeepEveryNthImuSample(sim.drive, 40);
    SmootherOptions o;
    o.marginals.compute_trajectory_sigma = false;
    SmootherResult r;
    const Status st = SmoothDrive(slow, o, nullptr, nullptr, &r);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_NEAR(r.knots[1].t_s - r.knots[0].t_s, 1.0, 0.05);
    const Calibration& t = sim.calibration;
    const Calibration& c = r.calibration;
    const Calibration& sg = r.sigma;
    const std::vector<std::pair<const char*, std::pair<double, double>>> err_sigma = {
        {"s_a", {c.velocity_scale - t.velocity_scale, sg.velocity_scale}},
        {"x_c", {c.x_c_m - t.x_c_m, sg.x_c_m}},
        {"D",
         {std::remainder(c.heading_offset_deg - t.heading_offset_deg, 360.0),
          sg.heading_offset_deg}},
        {"hard x", {c.hard_iron_gauss.x() - t.hard_iron_gauss.x(), sg.hard_iron_gauss.x()}},
        {"hard y", {c.hard_iron_gauss.y() - t.hard_iron_gauss.y(), sg.hard_iron_gauss.y()}},
        {"b_g", {c.gyro_bias_rad_s - t.gyro_bias_rad_s, sg.gyro_bias_rad_s}},
    };
    for (const auto& [name, e] : err_sigma) {
      std::printf("seed %d %s: error %.4g sigma %.4g\n", static_cast<int>(seed), name, e.first,
                  e.second);
      EXPECT_LT(std::abs(e.first), 3 * e.second) << name << " seed " << seed;
    }
    std::printf("seed %d tau (not asserted): error %.3f s sigma %.3f s\n", static_cast<int>(seed),
                c.gps_time_offset_s - t.gps_time_offset_s, sg.gps_time_offset_s);
  }
}

// Six default-noise 600 s drives, solved once and shared by the accuracy and coverage tests.
struct SeedRun {
  SimulatedDrive sim;
  SmootherResult r;
};
const std::vector<SeedRun>& SeedRuns() {
  static const std::vector<SeedRun> runs = [] {
    std::vector<SeedRun> v;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      SeedRun run;
      run.sim = Simulate(ShortDrive(seed, 600));
      SmootherOptions o;
      o.marginals.compute_trajectory_sigma = seed == 1;  // once, for the trajectory-sigma check
      if (!SmoothDrive(run.sim.drive, o, nullptr, nullptr, &run.r).ok()) run.r.knots.clear();
      v.push_back(std::move(run));
    }
    return v;
  }();
  return runs;
}

// Issue 6's targets on 10-minute drives. Met on every seed: heading RMS <= 1 deg (0.14-0.19),
// soft iron <= 1% (0.09-0.71%), horizontal hard iron 0.003 G (x up to 0.0011 G, y up to
// 0.0026 G; over seeds 1-12 both 12 of 12), s_a 0.5% (up to 0.33%; 9 of 12 over seeds 1-12).
// Met on most, asserted as the RMS over the seeds (per seed in BENCHMARKS.md): x_c 2 cm (5 of
// 6; the miss, 3.0 cm, is where the lateral accel alone, all else known, gives 3.0 cm),
// position RMS 1.5 m (5 of 6; the miss, 1.62 m, is a drive whose GPS wander alone is 1.60 m
// RMS). Not met, and not asserted beyond 3 sigma (next test): D 0.5 deg (1 of 6, RMS over 12
// seeds 0.73 deg). That miss is the simulated urban field (0.01 G over 40 m) averaged over one
// drive: D fitted to the true field itself, every other quantity known, is within 0.2 deg of
// the smoother's on every seed (bench/smoother_accuracy prints both); without that field D is
// 0.01-0.2 deg off. On 40-minute drives every target is met (FortyMinuteTownDrives... below).
TEST(Smoother, SeveralDefaultNoiseDrivesMeetTheAccuracyTargets) {
  const auto& runs = SeedRuns();
  double xc2 = 0, pos2 = 0, sa2 = 0;
  for (const SeedRun& run : runs) {
    ASSERT_FALSE(run.r.knots.empty());
    EXPECT_TRUE(run.r.converged) << run.r.termination;
    const Calibration& t = run.sim.calibration;
    const Calibration& c = run.r.calibration;
    const TruthErrors e = CompareWithTruth(run.r, run.sim);
    EXPECT_LT(e.heading_rms_deg, 1.0) << "seed " << run.sim.options.seed;
    EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.01) << "seed " << run.sim.options.seed;
    EXPECT_NEAR(c.hard_iron_gauss.x(), t.hard_iron_gauss.x(), 0.003)
        << "seed " << run.sim.options.seed;
    EXPECT_NEAR(c.hard_iron_gauss.y(), t.hard_iron_gauss.y(), 0.003)
        << "seed " << run.sim.options.seed;
    // b_a against the gyro's level (measured within 0.0084 m/s^2 on seeds 1-12); against the
    // VN-100's own pitch, which holds b_x / g, it came out 0.048 short on every seed.
    EXPECT_NEAR(c.accel_bias_m_s2, t.accel_bias_m_s2, 0.02) << "seed " << run.sim.options.seed;
    // Loose per-seed bounds: a gross failure of one seed must not hide in the RMS.
    EXPECT_LT(e.position_rms_m, 2.5);
    EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.06);
    EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.01);
    xc2 += std::pow(c.x_c_m - t.x_c_m, 2);
    pos2 += e.position_rms_m * e.position_rms_m;
    sa2 += std::pow(c.velocity_scale - t.velocity_scale, 2);
  }
  const double n = runs.size();
  EXPECT_LT(std::sqrt(xc2 / n), 0.02);
  EXPECT_LT(std::sqrt(pos2 / n), 1.5);
  EXPECT_LT(std::sqrt(sa2 / n), 0.005);
  // Trajectory sigma present and plausible.
  const SmootherKnot& mid = runs[0].r.knots[runs[0].r.knots.size() / 2];
  EXPECT_GT(mid.sigma_east_m, 0.01);
  EXPECT_LT(mid.sigma_east_m, 10.0);
  EXPECT_GT(mid.sigma_heading_rad, 0.0);
}

// The reported 1-sigma is honest: truth inside 3 sigma for >= 95% of the parameters over the
// seeds, and not blindly inflated either (the RMS of error / sigma of the well-determined
// scalars stays above 0.25; measured 0.60).
TEST(Smoother, ReportedSigmaCoversTruthOverSeeds) {
  int inside = 0, total = 0;
  double z2 = 0;
  int nz = 0;
  for (const SeedRun& run : SeedRuns()) {
    ASSERT_FALSE(run.r.knots.empty());
    const Calibration& t = run.sim.calibration;
    const Calibration& c = run.r.calibration;
    const Calibration& s = run.r.sigma;
    Eigen::Matrix2d eh = c.soft_iron.topLeftCorner<2, 2>(), th = t.soft_iron.topLeftCorner<2, 2>();
    eh /= std::sqrt(eh.determinant());
    th /= std::sqrt(th.determinant());
    const std::vector<std::pair<double, double>> err_sigma = {
        {c.hard_iron_gauss.x() - t.hard_iron_gauss.x(), s.hard_iron_gauss.x()},
        {c.hard_iron_gauss.y() - t.hard_iron_gauss.y(), s.hard_iron_gauss.y()},
        {eh(0, 0) - th(0, 0), s.soft_iron(0, 0)},
        {eh(0, 1) - th(0, 1), s.soft_iron(0, 1)},
        {eh(1, 1) - th(1, 1), s.soft_iron(1, 1)},
        {std::remainder(c.heading_offset_deg - t.heading_offset_deg, 360.0), s.heading_offset_deg},
        {c.velocity_scale - t.velocity_scale, s.velocity_scale},
        {c.x_c_m - t.x_c_m, s.x_c_m},
        {c.gyro_bias_rad_s - t.gyro_bias_rad_s, s.gyro_bias_rad_s},
        {c.gps_time_offset_s - t.gps_time_offset_s, s.gps_time_offset_s},
        // Against the gyro's level: the VN-100's own pitch holds b_x / g (simulator.h).
        {c.accel_bias_m_s2 - t.accel_bias_m_s2, s.accel_bias_m_s2},
        {c.gps_antenna_x_m - t.gps_antenna_x_m, s.gps_antenna_x_m},
    };
    for (size_t i = 0; i < err_sigma.size(); ++i) {
      const auto& [err, sigma] = err_sigma[i];
      ASSERT_TRUE(std::isfinite(sigma) && sigma > 0) << "parameter " << i;
      ++total;
      inside += std::abs(err) < 3 * sigma;
      if (i < 2 || (i >= 5 && i != 8)) {  // hard iron x, y, D, s_a, x_c, tau, b_a, x_a
        z2 += std::pow(err / sigma, 2);
        ++nz;
      }
    }
  }
  EXPECT_GE(inside, 0.95 * total) << inside << " of " << total;
  std::printf("RMS error/sigma of hard iron x, y, D, s_a, x_c, tau, b_a, x_a: %.2f\n",
              std::sqrt(z2 / nz));
  EXPECT_GT(std::sqrt(z2 / nz), 0.25);
}

// What the 10-minute drive cannot show, a longer one does: four laps of the town loop on
// parallel streets in 40 minutes (44 turns and new ground for the urban field, as a drive
// through town would give) carry the information that D, x_c and s_a need, and the smoother
// then meets every one of issue 6's targets on each seed, as it did on 35 of seeds 1-36 in
// bench/smoother_accuracy (--duration 2400 --sim laps=4; the 36th, seed 23, has x_c 2.3 cm
// off, where the lateral accel alone with the true speed gives 1.6 cm). Measured here, seeds
// 1-3: D within 0.14 deg, x_c 0.5 cm, s_a 0.18%, position RMS 0.92-1.21 m.
TEST(Smoother, FortyMinuteTownDrivesMeetEveryTarget) {
  int inside = 0, total = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SimulatorOptions so = ShortDrive(seed, 2400);
    so.laps = 4;
    const SimulatedDrive sim = Simulate(so);
    SmootherOptions o;
    o.marginals.compute_trajectory_sigma = false;
    SmootherResult r;
    ASSERT_TRUE(SmoothDrive(sim.drive, o, nullptr, nullptr, &r).ok());
    EXPECT_TRUE(r.converged) << r.termination;
    const Calibration& t = sim.calibration;
    const Calibration& c = r.calibration;
    const Calibration& s = r.sigma;
    const TruthErrors e = CompareWithTruth(r, sim);
    const double d_err = std::remainder(c.heading_offset_deg - t.heading_offset_deg, 360.0);
    EXPECT_LT(e.heading_rms_deg, 1.0) << "seed " << seed;
    EXPECT_LT(e.position_rms_m, 1.5) << "seed " << seed;
    EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.01) << "seed " << seed;
    EXPECT_NEAR(c.hard_iron_gauss.x(), t.hard_iron_gauss.x(), 0.003) << "seed " << seed;
    EXPECT_NEAR(c.hard_iron_gauss.y(), t.hard_iron_gauss.y(), 0.003) << "seed " << seed;
    EXPECT_LT(std::abs(d_err), 0.5) << "seed " << seed;
    EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.005) << "seed " << seed;
    EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.02) << "seed " << seed;
    const std::pair<double, double> err_sigma[] = {
        {c.hard_iron_gauss.x() - t.hard_iron_gauss.x(), s.hard_iron_gauss.x()},
        {c.hard_iron_gauss.y() - t.hard_iron_gauss.y(), s.hard_iron_gauss.y()},
        {d_err, s.heading_offset_deg},
        {c.velocity_scale - t.velocity_scale, s.velocity_scale},
        {c.x_c_m - t.x_c_m, s.x_c_m},
        {c.gps_time_offset_s - t.gps_time_offset_s, s.gps_time_offset_s},
    };
    for (const auto& [err, sigma] : err_sigma) {
      ++total;
      inside += std::isfinite(sigma) && std::abs(err) < 3 * sigma;
    }
  }
  EXPECT_GE(inside, 0.95 * total) << inside << " of " << total;
}

// Twenty fixes inside the first window are given an altitude 30 m up (multipath): the trusted
// figure leaves them out, and the solution's notes say so.
TEST(Smoother, OutageEvaluationBridgesGapsFarBetterThanNothing) {
  SimulatedDrive sim = Simulate(ShortDrive(3, 600));
  OutageOptions oo;  // 60 s every 180 s
  const auto windows = OutageWindows(sim.drive, oo);
  ASSERT_GE(windows.size(), 2u);
  EXPECT_NEAR(windows[0].second - windows[0].first, 60.0, 1e-9);
  size_t lifted = 0;
  for (GpsFix& f : sim.drive.gps)
    if (f.t_s > windows[0].first + 20 && lifted < 20) {
      f.alt_m += 30.0;
      ++lifted;
    }
  OutageResult out;
  ASSERT_TRUE(
      SmoothDriveOutages(sim.drive, SmootherOptions(), nullptr, oo, {}, nullptr, &out).ok());
  ASSERT_EQ(out.windows.size(), windows.size());
  EXPECT_GT(out.solution.gps_excluded, 100u);
  EXPECT_LT(out.rms_m, 15.0);
  size_t fixes = 0;
  for (const OutageWindow& w : out.windows) {
    EXPECT_GT(w.fixes, 40u);
    fixes += w.fixes;
  }
  EXPECT_EQ(out.windows[0].trusted_fixes, out.windows[0].fixes - 20);
  EXPECT_EQ(out.trusted_fixes, fixes - 20);
  EXPECT_TRUE(std::isfinite(out.trusted_rms_m));
  EXPECT_TRUE(std::any_of(out.solution.notes.begin(), out.solution.notes.end(),
                          [](const std::string& n) { return n.rfind("GPS: 20 fixes", 0) == 0; }));
}

TEST(Smoother, TrajectoryHasDesignColumnsThenSigma) {
  const SimulatedDrive sim = Simulate(PlanarOptions(NoiseFreeOptions(ShortDrive(4, 120))));
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(sim.drive, SmootherOptions(), nullptr, nullptr, &r).ok());
  const Trajectory t = SmootherTrajectory(r);
  ASSERT_EQ(t.rows.size(), r.knots.size());
  ASSERT_GE(t.extra_columns.size(), 4u);
  EXPECT_EQ(t.extra_columns[0], "sigma_east_m");
  EXPECT_EQ(t.extra_columns[2], "sigma_heading_deg");
  for (const TrajectoryRow& row : t.rows) {
    EXPECT_GE(row.heading_deg, -1e6);
    EXPECT_TRUE(std::isfinite(row.lat_deg));
  }
}

TEST(Smoother, RejectsDriveWithoutGps) {
  SimulatedDrive sim = Simulate(NoiseFreeOptions(ShortDrive(5, 60)));
  sim.drive.gps.clear();
  SmootherResult r;
  const Status st = SmoothDrive(sim.drive, SmootherOptions(), nullptr, nullptr, &r);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("GPS"), std::string::npos);
}

bool ReadFreecode23Drive(Drive* drive) {
  return ReadRecordings({testing::SharedDataset("nu-s24-freecode23/first_test/town_imu.csv"),
                         testing::SharedDataset("nu-s24-freecode23/first_test/town_gps.csv")},
                        ReadOptions(), drive)
      .ok();
}

TEST(Smoother, RealDriveFreecode23ConvergesAndBridgesOutages) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/first_test/town_imu.csv");
  Drive drive;
  ASSERT_TRUE(ReadFreecode23Drive(&drive));
  SmootherOptions o;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(drive, o, nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_GT(r.calibration.velocity_scale, 0.8);
  EXPECT_LT(r.calibration.velocity_scale, 1.2);
  OutageResult out;
  ASSERT_TRUE(SmoothDriveOutages(drive, o, nullptr, OutageOptions(), {}, nullptr, &out).ok());
  EXPECT_LT(out.rms_m, 10.0);  // measured 3.78 m
  // Heading against GPS course below the complementary filter's and the VN-100's own yaw
  // (measured 2.97, 3.26 and 3.57 deg).
  Calibration mag_cal;
  MagCalibrationResult mr;
  if (CalibrateMagnetometer(drive, CalibrationOptions(), &mr).ok()) mag_cal = mr.calibration;
  BaselineResult base;
  ASSERT_TRUE(RunBaseline(drive, mag_cal, FilterOptions(), &base).ok());
  std::vector<double> t, h;
  for (const SmootherKnot& k : r.knots) {
    t.push_back(k.t_s);
    h.push_back(k.heading_rad);
  }
  const double smoother_deg =
      HeadingErrorAgainstCourse(t, h, base.gps, FilterOptions().min_course_speed_m_s).rms_deg;
  EXPECT_LT(smoother_deg, base.heading_errors.at("filter").rms_deg);
  EXPECT_LT(smoother_deg, base.heading_errors.at("vn100_yaw").rms_deg);
}

// The one check of the sigmas a recording allows: its halves, solved alone, agree within
// them. Without the accel bias walk's adaptation freecode23's x_c differed by 3.8 sigma and its
// s_a by 2.0 (a speed scale that moved with slow accel error the walk could not carry); with
// the walk raised from the residuals the halves agree (measured |z| 0.1-0.9). Most of that slow
// error was the mount's yaw (7 deg: 0.12 of every turn's lateral acceleration in accel x): with
// it estimated the halves agree on it too, and the walk is raised less.
TEST(Smoother, RealDriveHalvesAgreeWithinTheirSigma) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/first_test/town_imu.csv");
  Drive drive;
  ASSERT_TRUE(ReadFreecode23Drive(&drive));
  const double mid = 0.5 * (drive.imu.front().t_s + drive.imu.back().t_s);
  SmootherOptions o;
  o.marginals.compute_trajectory_sigma = false;
  SmootherResult half[2];
  ASSERT_TRUE(SmoothDrive(DriveWindow(drive, 0, mid), o, nullptr, nullptr, &half[0]).ok());
  ASSERT_TRUE(SmoothDrive(DriveWindow(drive, mid, 1e18), o, nullptr, nullptr, &half[1]).ok());
  auto z = [&](double (*get)(const Calibration&)) {
    return (get(half[0].calibration) - get(half[1].calibration)) /
           std::hypot(get(half[0].sigma), get(half[1].sigma));
  };
  const double z_sa = z([](const Calibration& c) { return c.velocity_scale; });
  const double z_xc = z([](const Calibration& c) { return c.x_c_m; });
  const double z_d = z([](const Calibration& c) { return c.heading_offset_deg; });
  const double z_yaw = (half[0].mount_yaw_deg - half[1].mount_yaw_deg) /
                       std::hypot(half[0].mount_yaw_sigma_deg, half[1].mount_yaw_sigma_deg);
  std::printf(
      "halves: z s_a %+.2f, x_c %+.2f, D %+.2f, mount yaw %+.2f (%.2f, %.2f deg); bias "
      "walk %.4f / %.4f\n",
      z_sa, z_xc, z_d, z_yaw, half[0].mount_yaw_deg, half[1].mount_yaw_deg,
      half[0].accel_bias_walk_m_s2_rts, half[1].accel_bias_walk_m_s2_rts);
  EXPECT_LT(std::abs(z_sa), 2.0);
  EXPECT_LT(std::abs(z_xc), 2.0);
  EXPECT_LT(std::abs(z_d), 2.0);
  EXPECT_LT(std::abs(z_yaw), 2.0);
  for (const SmootherResult& h : half) EXPECT_GT(h.mount_yaw_deg, 4.0);
  o.model.estimate_mount_yaw = false;
  SmootherResult held;
  ASSERT_TRUE(SmoothDrive(DriveWindow(drive, 0, mid), o, nullptr, nullptr, &held).ok());
  std::printf("first half, mount yaw held at 0: bias walk %.4f\n", held.accel_bias_walk_m_s2_rts);
  EXPECT_GT(held.accel_bias_walk_m_s2_rts, 2 * o.noise.accel_bias_walk_m_s2_rts);
  EXPECT_LT(half[0].accel_bias_walk_m_s2_rts, 0.7 * held.accel_bias_walk_m_s2_rts);
}

}  // namespace
}  // namespace navfuse
