// The smoother end to end on simulated drives with known truth, and on real recordings.
#include "estimator/smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "drivers/recording.h"
#include "estimator/simulator.h"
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
    const Eigen::Vector2d p = PositionAt(r, e.t_s);
    h2 += dh * dh;
    p2 += std::pow(p.x() - e.east_m, 2) + std::pow(p.y() - e.north_m, 2);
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

TEST(Smoother, NoiseFreePlanarDriveRecoversTheModel) {
  const SimulatedDrive sim = Simulate(PlanarOptions(NoiseFreeOptions(ShortDrive(1, 400))));
  SmootherOptions o;
  o.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(RunSmoother(sim.drive, o, nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.converged) << r.termination;
  const Calibration& t = sim.calibration;
  const Calibration& c = r.calibration;
  EXPECT_NEAR(c.heading_offset_deg, t.heading_offset_deg, 0.3);
  EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.1);
  EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.01);
  EXPECT_NEAR(c.gps_time_offset_s, t.gps_time_offset_s, 0.03);
  EXPECT_NEAR(c.gyro_bias_rad_s, t.gyro_bias_rad_s, 1e-4);
  EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.01);
  const TruthErrors e = CompareWithTruth(r, sim);
  EXPECT_LT(e.heading_rms_deg, 0.3);
  EXPECT_LT(e.position_rms_m, 0.5);
}

TEST(Smoother, DefaultNoiseDriveMeetsAccuracyAndSigmaCoversTruth) {
  const SimulatedDrive sim = Simulate(ShortDrive(2, 600));
  SmootherResult r;
  ASSERT_TRUE(RunSmoother(sim.drive, SmootherOptions(), nullptr, nullptr, &r).ok());
  const Calibration& t = sim.calibration;
  const Calibration& c = r.calibration;
  const Calibration& s = r.sigma;
  EXPECT_NEAR(c.heading_offset_deg, t.heading_offset_deg, 1.0);
  EXPECT_NEAR(c.velocity_scale, t.velocity_scale, 0.01);
  EXPECT_NEAR(c.x_c_m, t.x_c_m, 0.3);
  EXPECT_LT(SoftIronError(c.soft_iron, t.soft_iron), 0.02);
  const TruthErrors e = CompareWithTruth(r, sim);
  EXPECT_LT(e.heading_rms_deg, 1.0);
  EXPECT_LT(e.position_rms_m, 3.0);
  // Reported sigma: finite, positive, and truth within 3 sigma for the scalar globals.
  for (double v : {s.heading_offset_deg, s.velocity_scale, s.x_c_m, s.gps_time_offset_s})
    EXPECT_TRUE(std::isfinite(v) && v > 0);
  EXPECT_LT(std::abs(c.heading_offset_deg - t.heading_offset_deg), 3 * s.heading_offset_deg);
  EXPECT_LT(std::abs(c.velocity_scale - t.velocity_scale), 3 * s.velocity_scale);
  EXPECT_LT(std::abs(c.x_c_m - t.x_c_m), 3 * s.x_c_m);
  for (int i = 0; i < 2; ++i)
    EXPECT_LT(std::abs(c.hard_iron_gauss[i] - t.hard_iron_gauss[i]), 3 * s.hard_iron_gauss[i]);
  // Trajectory sigma present and plausible.
  const SmootherKnot& mid = r.knots[r.knots.size() / 2];
  EXPECT_GT(mid.sigma_east_m, 0.01);
  EXPECT_LT(mid.sigma_east_m, 10.0);
  EXPECT_GT(mid.sigma_heading_rad, 0.0);
}

TEST(Smoother, OutageEvaluationBridgesGapsFarBetterThanNothing) {
  const SimulatedDrive sim = Simulate(ShortDrive(3, 600));
  OutageOptions oo;  // 60 s every 180 s
  const auto windows = OutageWindows(sim.drive, oo);
  ASSERT_GE(windows.size(), 2u);
  EXPECT_NEAR(windows[0].second - windows[0].first, 60.0, 1e-9);
  OutageResult out;
  ASSERT_TRUE(EvaluateOutages(sim.drive, SmootherOptions(), nullptr, oo, {}, nullptr, &out).ok());
  ASSERT_EQ(out.windows.size(), windows.size());
  EXPECT_GT(out.solution.gps_excluded, 100u);
  EXPECT_LT(out.rms_m, 15.0);
  for (const OutageWindow& w : out.windows) EXPECT_GT(w.fixes, 40u);
}

TEST(Smoother, TrajectoryHasDesignColumnsThenSigma) {
  const SimulatedDrive sim = Simulate(PlanarOptions(NoiseFreeOptions(ShortDrive(4, 120))));
  SmootherResult r;
  ASSERT_TRUE(RunSmoother(sim.drive, SmootherOptions(), nullptr, nullptr, &r).ok());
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
  const Status st = RunSmoother(sim.drive, SmootherOptions(), nullptr, nullptr, &r);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("GPS"), std::string::npos);
}

TEST(Smoother, RealDriveFreecode23ConvergesAndBridgesOutages) {
  NAVFUSE_REQUIRE_DATASET("nu-s24-freecode23/first_test/town_imu.csv");
  Drive drive;
  ASSERT_TRUE(ReadRecordings({testing::SharedDataset("nu-s24-freecode23/first_test/town_imu.csv"),
                              testing::SharedDataset("nu-s24-freecode23/first_test/town_gps.csv")},
                             ReadOptions(), &drive)
                  .ok());
  SmootherOptions o;
  o.compute_trajectory_sigma = false;
  SmootherResult r;
  ASSERT_TRUE(RunSmoother(drive, o, nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_GT(r.calibration.velocity_scale, 0.8);
  EXPECT_LT(r.calibration.velocity_scale, 1.2);
  OutageResult out;
  ASSERT_TRUE(EvaluateOutages(drive, o, nullptr, OutageOptions(), {}, nullptr, &out).ok());
  EXPECT_LT(out.rms_m, 10.0);
}

}  // namespace
}  // namespace navfuse
