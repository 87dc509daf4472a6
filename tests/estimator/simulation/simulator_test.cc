#include "estimator/simulation/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SimulatorOptions Short(double duration_s) {
  SimulatorOptions o;
  o.duration_s = duration_s;
  return o;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}
double Std(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() < 2 ? 0 : std::sqrt(s / (v.size() - 1));
}

TEST(SimulatorTest, SameSeedGivesByteIdenticalFiles) {
  testing::TempDir dir;
  SimulatorOptions o = Short(150);
  o.circles = 2;
  ASSERT_TRUE(WriteSimulation(Simulate(o), dir.File("a.log"), dir.File("a.json")).ok());
  ASSERT_TRUE(WriteSimulation(Simulate(o), dir.File("b.log"), dir.File("b.json")).ok());
  const std::string a = ReadAll(dir.File("a.log"));
  EXPECT_GT(a.size(), 100000u);
  EXPECT_EQ(a, ReadAll(dir.File("b.log")));
  // The JSON names its own trajectory file; compare with that name swapped.
  std::string ja = ReadAll(dir.File("a.json")), jb = ReadAll(dir.File("b.json"));
  const size_t p = jb.find("b_trajectory.csv");
  ASSERT_NE(p, std::string::npos);
  jb.replace(p, 1, "a");
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(ReadAll(dir.File("a_trajectory.csv")), ReadAll(dir.File("b_trajectory.csv")));
  o.seed = 2;
  ASSERT_TRUE(WriteSimulation(Simulate(o), dir.File("c.log"), dir.File("c.json")).ok());
  EXPECT_NE(a, ReadAll(dir.File("c.log")));
}

TEST(SimulatorTest, LogReadsBackWithNoRejectsAndValidChecksums) {
  testing::TempDir dir;
  SimulatorOptions o = Short(300);
  o.gps_frozen_probability = 0.03;  // make sure repeats are in the log
  const SimulatedDrive sim = Simulate(o);
  ASSERT_TRUE(WriteSimulation(sim, dir.File("d.log"), dir.File("d.json")).ok());

  // Every line: a sentence whose checksum matches the XOR of its body.
  size_t vnymr = 0, gga = 0, rmc = 0;
  for (const LogLine& l : sim.drive.lines) {
    const size_t star = l.text.rfind('*');
    ASSERT_NE(star, std::string::npos) << l.text;
    const unsigned want = std::stoul(l.text.substr(star + 1), nullptr, 16);
    EXPECT_EQ(want, NmeaChecksum(std::string_view(l.text).substr(1, star - 1))) << l.text;
    SentenceResult r = ParseSentence(l.text);
    ASSERT_TRUE(r) << l.text << ": " << r.error;
    vnymr += std::holds_alternative<VnymrSentence>(*r.sentence);
    gga += std::holds_alternative<GgaSentence>(*r.sentence);
    rmc += std::holds_alternative<RmcSentence>(*r.sentence);
  }
  EXPECT_EQ(vnymr, static_cast<size_t>(sim.summary.imu_samples));
  EXPECT_EQ(gga, static_cast<size_t>(sim.summary.gps_fixes));
  EXPECT_EQ(rmc, gga);
  for (size_t i = 1; i < sim.drive.lines.size(); ++i)
    ASSERT_LE(sim.drive.lines[i - 1].t_ns, sim.drive.lines[i].t_ns);

  Drive back;
  Status st = ReadRecordings({dir.File("d.log")}, ReadOptions{}, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(back.rejects.empty())
      << back.rejects.size()
      << " rejects, first: " << (back.rejects.empty() ? "" : back.rejects[0].reason);
  EXPECT_EQ(back.imu.size(), static_cast<size_t>(sim.summary.imu_samples));
  const size_t sent_fixes = sim.drive.gps.size();
  EXPECT_EQ(back.gps.size(), sent_fixes);
  EXPECT_GT(sim.summary.gps_frozen, 0);
  EXPECT_GT(sim.summary.gps_no_fix, 20);
  EXPECT_GT(back.no_fix_count, 0u);
  // Read back within the sentences' rounding.
  ASSERT_FALSE(back.imu.empty());
  for (size_t i = 0; i < back.imu.size(); i += 97) {
    const ImuSample& a = sim.drive.imu[i];
    const ImuSample& b = back.imu[i];
    EXPECT_NEAR(a.t_s, b.t_s, 1e-6);
    EXPECT_NEAR(a.gyro_rad_s.z(), b.gyro_rad_s.z(), 1e-6);
    EXPECT_NEAR(a.accel_m_s2.y(), b.accel_m_s2.y(), 1e-3);
    EXPECT_NEAR(a.mag_gauss.x(), b.mag_gauss.x(), 1e-4);
  }
}

// Integrating the noise-free gyro (bias removed) gives the truth heading.
TEST(SimulatorTest, NoiseFreeGyroIntegratesToTruthHeading) {
  SimulatorOptions o = PlanarOptions(NoiseFreeOptions(Short(400)));
  const SimulatedDrive sim = Simulate(o);
  ASSERT_EQ(sim.drive.imu.size(), sim.truth.size());
  double psi = sim.truth[0].heading_rad, max_err = 0;
  for (size_t k = 1; k < sim.truth.size(); ++k) {
    const double dt = sim.truth[k].t_s - sim.truth[k - 1].t_s;
    const double w0 = sim.drive.imu[k - 1].gyro_rad_s.z() - sim.truth[k - 1].gyro_bias_z_rad_s;
    const double w1 = sim.drive.imu[k].gyro_rad_s.z() - sim.truth[k].gyro_bias_z_rad_s;
    psi += 0.5 * (w0 + w1) * dt;
    max_err = std::max(max_err, std::fabs(psi - sim.truth[k].heading_rad));
  }
  EXPECT_LT(max_err, 1e-3);
  // Total turning: 5 circles then a closed loop of net one right-angle turn... at least the
  // circles must be there.
  EXPECT_GT(sim.truth.back().heading_rad - sim.truth.front().heading_rad, 2 * kPi * 5 - 0.1);

  // With hills, camber, mount tilt and body roll the gyro z axis is no longer vertical: the
  // yaw rate it sees is short by 1 - cos(tilt), ~1 deg over the 5 circles' 31 rad.
  const SimulatedDrive tilted = Simulate(NoiseFreeOptions(Short(400)));
  psi = tilted.truth[0].heading_rad;
  max_err = 0;
  for (size_t k = 1; k < tilted.truth.size(); ++k) {
    const double dt = tilted.truth[k].t_s - tilted.truth[k - 1].t_s;
    psi += 0.5 * dt *
           (tilted.drive.imu[k - 1].gyro_rad_s.z() + tilted.drive.imu[k].gyro_rad_s.z() -
            tilted.truth[k - 1].gyro_bias_z_rad_s - tilted.truth[k].gyro_bias_z_rad_s);
    max_err = std::max(max_err, std::fabs(psi - tilted.truth[k].heading_rad));
  }
  EXPECT_LT(max_err, 2.0 * kDeg);
  EXPECT_GT(max_err, 1e-3);  // the 3-D effects are there
}

// a_y = w V + w_dot x_c and s_a a_x - b_a = V_dot - w^2 x_c on the planar model.
TEST(SimulatorTest, AccelerometerFollowsTheVehicleModel) {
  SimulatorOptions o = PlanarOptions(NoiseFreeOptions(Short(400)));
  o.x_c_m = 1.5;
  const SimulatedDrive sim = Simulate(o);
  double max_ay = 0, max_lever = 0, max_ax = 0;
  for (size_t k = 0; k < sim.truth.size(); ++k) {
    const TruthEpoch& t = sim.truth[k];
    const ImuSample& s = sim.drive.imu[k];
    const double ay_model = t.yaw_rate_rad_s * t.speed_m_s + t.yaw_accel_rad_s2 * o.x_c_m;
    EXPECT_NEAR(s.accel_m_s2.y() - o.accel_bias_y_m_s2, ay_model, 1e-9) << k;
    const double ax_model = t.accel_m_s2 - t.yaw_rate_rad_s * t.yaw_rate_rad_s * o.x_c_m;
    EXPECT_NEAR(o.velocity_scale * s.accel_m_s2.x() - t.accel_bias_x_m_s2, ax_model, 1e-9) << k;
    EXPECT_NEAR(s.accel_m_s2.z() - o.accel_bias_z_m_s2, -9.80665, 1e-9);
    max_ay = std::max(max_ay, std::fabs(ay_model));
    max_ax = std::max(max_ax, std::fabs(t.accel_m_s2));
    max_lever = std::max(max_lever, std::fabs(t.yaw_accel_rad_s2 * o.x_c_m));
  }
  EXPECT_GT(max_ay, 1.0);     // circles at 6 m/s, 25 m: 1.44 m/s^2
  EXPECT_GT(max_ax, 0.8);     // speeding up and braking
  EXPECT_GT(max_lever, 0.2);  // entering and leaving turns: x_c is observable

  // With hills, camber, body roll and mount tilt the same relation holds once gravity through
  // the IMU's roll is added (the rest of the 3-D terms are small).
  const SimulatedDrive real = Simulate(NoiseFreeOptions(Short(400)));
  std::vector<double> resid, gravity;
  for (const TruthEpoch& t : real.truth) {
    const double g_y = -9.80665 * std::sin(t.roll_rad) * std::cos(t.pitch_rad);
    gravity.push_back(g_y);
    resid.push_back(t.force_m_s2.y() - g_y -
                    (t.yaw_rate_rad_s * t.speed_m_s + t.yaw_accel_rad_s2 * real.options.x_c_m));
  }
  EXPECT_LT(std::fabs(Mean(resid)), 0.02);
  EXPECT_LT(Std(resid), 0.05);
  EXPECT_GT(Std(gravity), 0.05);  // the coupling is there to be modelled
}

// Road vibration about x and y rocks the body by a bounded angle: its rate has the option's sigma
// per sample, and its integral stays within a few hundredths of a degree (a white rate of that
// sigma would wander by degrees over the drive).
TEST(SimulatorTest, RoadVibrationRocksTheBodyByABoundedAngle) {
  SimulatorOptions o = NoiseFreeOptions(Short(400));
  const SimulatedDrive calm = Simulate(o);
  o.gyro_vibration_rad_s = 0.0005;
  o.gyro_vibration_per_speed = 0.0012;
  const SimulatedDrive rough = Simulate(o);
  ASSERT_EQ(calm.drive.imu.size(), rough.drive.imu.size());
  double angle = 0, max_angle = 0, sum2 = 0, expected2 = 0;
  for (size_t k = 1; k < rough.drive.imu.size(); ++k) {
    const double d = rough.drive.imu[k].gyro_rad_s.y() - calm.drive.imu[k].gyro_rad_s.y();
    angle += d * (rough.truth[k].t_s - rough.truth[k - 1].t_s);
    max_angle = std::max(max_angle, std::fabs(angle));
    sum2 += d * d;
    expected2 +=
        std::pow(o.gyro_vibration_rad_s + o.gyro_vibration_per_speed * rough.truth[k].speed_m_s, 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / expected2), 1.0, 0.05);
  EXPECT_LT(max_angle, 0.1 * kDeg);
}

// The AHRS pitch that follows the acceleration (ahrs_pitch_per_accel_deg): reported pitch minus
// the truth's is that many degrees per m/s^2 of V_dot low-passed over ahrs_pitch_accel_time_s,
// on top of the constant tilt bias; 0 leaves the truth's pitch.
TEST(SimulatorTest, AhrsPitchFollowsTheLowPassedAcceleration) {
  SimulatorOptions o = NoiseFreeOptions(Short(400));
  o.ahrs_pitch_per_accel_deg = 2.0;
  o.ahrs_pitch_accel_time_s = 16.0;
  const SimulatedDrive leak = Simulate(o);
  o.ahrs_pitch_per_accel_deg = 0.0;
  const SimulatedDrive exact = Simulate(o);
  ASSERT_EQ(leak.drive.imu.size(), leak.truth.size());
  ASSERT_EQ(exact.drive.imu.size(), leak.truth.size());
  double lp = 0, max_err = 0, max_leak = 0;
  for (size_t k = 0; k < leak.truth.size(); ++k) {
    const double dt = k ? leak.truth[k].t_s - leak.truth[k - 1].t_s : 0.0;
    lp += (1.0 - std::exp(-dt / o.ahrs_pitch_accel_time_s)) * (leak.truth[k].accel_m_s2 - lp);
    const double d = leak.drive.imu[k].pitch_rad - exact.drive.imu[k].pitch_rad;
    max_err = std::max(max_err, std::fabs(d - 2.0 * kDeg * lp));
    max_leak = std::max(max_leak, std::fabs(d));
  }
  EXPECT_LT(max_err, 1e-9);
  EXPECT_GT(max_leak, 0.5 * kDeg);  // a noticeable error after the accelerations
  // The exact drive's AHRS pitch is the truth's plus its constant tilt bias.
  double lo = 1e9, hi = -1e9;
  for (size_t k = 0; k < exact.truth.size(); ++k) {
    const double b = exact.drive.imu[k].pitch_rad - exact.truth[k].pitch_rad;
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  EXPECT_LT(hi - lo, 1e-9);
}

// The raw magnetometer lies on the ellipsoid |S (m - b)| = field; tilt-compensated magnetic
// heading = psi - D.
TEST(SimulatorTest, MagnetometerLiesOnTheTruthEllipsoid) {
  SimulatorOptions o = PlanarOptions(NoiseFreeOptions(Short(250)));
  const SimulatedDrive sim = Simulate(o);
  const Calibration& c = sim.calibration;
  EXPECT_DOUBLE_EQ(c.heading_offset_deg, -14.5);
  double max_dev = 0, max_head = 0;
  for (size_t k = 0; k < sim.drive.imu.size(); ++k) {
    const ImuSample& s = sim.drive.imu[k];
    const Eigen::Vector3d m = c.soft_iron * (s.mag_gauss - c.hard_iron_gauss);
    max_dev = std::max(max_dev, std::fabs(m.norm() - 0.52));
    // DESIGN tilt compensation with the true IMU roll/pitch.
    const double phi = sim.truth[k].roll_rad, th = sim.truth[k].pitch_rad;
    const double yaw = std::atan2(-m.y() * std::cos(phi) + m.z() * std::sin(phi),
                                  m.x() * std::cos(th) + m.y() * std::sin(th) * std::sin(phi) +
                                      m.z() * std::sin(th) * std::cos(phi));
    const double want = sim.truth[k].heading_rad - c.heading_offset_deg * kDeg;
    max_head = std::max(max_head, std::fabs(std::remainder(yaw - want, 2 * kPi)));
  }
  EXPECT_LT(max_dev, 1e-9);
  EXPECT_LT(max_head, 1e-6);
  // Tilted: the IMU's own yaw differs from the car's heading by the mount tilt's coupling.
  const SimulatedDrive tilted = Simulate(NoiseFreeOptions(Short(250)));
  double tilted_head = 0;
  for (size_t k = 0; k < tilted.drive.imu.size(); ++k) {
    const Eigen::Vector3d m = c.soft_iron * (tilted.drive.imu[k].mag_gauss - c.hard_iron_gauss);
    const double phi = tilted.truth[k].roll_rad, th = tilted.truth[k].pitch_rad;
    const double yaw = std::atan2(-m.y() * std::cos(phi) + m.z() * std::sin(phi),
                                  m.x() * std::cos(th) + m.y() * std::sin(th) * std::sin(phi) +
                                      m.z() * std::sin(th) * std::cos(phi));
    const double want = tilted.truth[k].heading_rad - c.heading_offset_deg * kDeg;
    tilted_head = std::max(tilted_head, std::fabs(std::remainder(yaw - want, 2 * kPi)));
  }
  EXPECT_LT(tilted_head, 0.1 * kDeg);
  // The raw samples are far off the sphere: the iron is really there.
  double raw_min = 1e9, raw_max = 0;
  for (const ImuSample& s : sim.drive.imu) {
    raw_min = std::min(raw_min, s.mag_gauss.norm());
    raw_max = std::max(raw_max, s.mag_gauss.norm());
  }
  EXPECT_GT(raw_max - raw_min, 0.2);

  // With the datasheet noise: on the ellipsoid within the noise, from the written log.
  SimulatorOptions noisy = Short(250);
  noisy.mag_disturbances = 0;
  noisy.mag_environment_gauss = 0;
  const SimulatedDrive n = Simulate(noisy);
  std::vector<double> radius;
  for (const LogLine& l : n.drive.lines) {
    if (l.stream != Stream::kImu) continue;
    SentenceResult r = ParseSentence(l.text);
    ASSERT_TRUE(r);
    const Eigen::Vector3d m = std::get<VnymrSentence>(*r.sentence).sample.mag_gauss;
    radius.push_back((c.soft_iron * (m - c.hard_iron_gauss)).norm());
  }
  EXPECT_NEAR(Mean(radius), 0.52, 0.001);
  EXPECT_NEAR(Std(radius), noisy.mag_noise_gauss, 0.5 * noisy.mag_noise_gauss);
}

TEST(SimulatorTest, AStreetsOwnFieldHoldsFromTurnToTurn) {
  SimulatorOptions o = NoiseFreeOptions(Short(600));
  o.mag_street_gauss = 0.02;
  const SimulatedDrive sim = Simulate(o);
  // On each straight of the loop (no yaw rate, moving) one field, its strength |m_ned + street|.
  std::vector<std::vector<double>> streets;
  bool on_straight = false;
  for (const TruthEpoch& e : sim.truth) {
    const bool straight = e.distance_m > 0 && e.speed_m_s > 0.5 && e.yaw_rate_rad_s == 0.0;
    if (straight && !on_straight) streets.emplace_back();
    if (straight) streets.back().push_back(e.mag_gauss.norm());
    on_straight = straight;
  }
  ASSERT_GE(streets.size(), 10u);  // the loop's 12 straights, less those its stops split
  std::vector<double> strength;
  for (const std::vector<double>& f : streets) {
    EXPECT_LT(*std::max_element(f.begin(), f.end()) - *std::min_element(f.begin(), f.end()), 1e-12);
    strength.push_back(f.front());
  }
  // From street to street it changes by about the field's sigma (0.02 G per axis).
  EXPECT_GT(Std(strength), 0.005);
  // Off, the strength is the Earth field's everywhere.
  const SimulatedDrive off = Simulate(NoiseFreeOptions(Short(600)));
  for (const TruthEpoch& e : off.truth) EXPECT_NEAR(e.mag_gauss.norm(), o.field_gauss, 1e-12);
}

// Errors of the fixes as written (parsed back from the sentences) against the truth.
struct GpsErrors {
  std::vector<double> east, north, latency;
};
GpsErrors ParsedGpsErrors(const SimulatedDrive& sim) {
  GpsErrors e;
  const LocalFrame frame(sim.options.origin_lat_deg, sim.options.origin_lon_deg);
  size_t f = 0;
  for (const LogLine& l : sim.drive.lines) {
    if (l.stream != Stream::kGps) continue;
    SentenceResult r = ParseSentence(l.text);
    if (!r || !std::holds_alternative<GgaSentence>(*r.sentence)) continue;
    const GgaSentence& g = std::get<GgaSentence>(*r.sentence);
    // A frozen repeat carries an older fix time: not a fix of its own.
    if (f < sim.fixes.size() && std::fmod(sim.fixes[f].fix_utc_s, 86400.0) - g.time_of_day_s > 0.5)
      continue;
    while (f < sim.fixes.size() &&
           std::fabs(std::fmod(sim.fixes[f].fix_utc_s, 86400.0) - g.time_of_day_s) > 1e-3)
      ++f;
    if (f == sim.fixes.size()) break;
    const TruthFix& t = sim.fixes[f];
    if (t.kind != FixKind::kGood) continue;
    const Eigen::Vector3d enu = frame.ToEnu(g.lat_deg, g.lon_deg);
    e.east.push_back((enu.x() - t.true_east_m) / t.hdop);
    e.north.push_back((enu.y() - t.true_north_m) / t.hdop);
    e.latency.push_back(l.t_ns * 1e-9 - t.fix_utc_s);
  }
  return e;
}

TEST(SimulatorTest, GpsErrorsHaveTheConfiguredStatistics) {
  SimulatorOptions o = Short(1500);
  o.imu_rate_hz = 10;  // faster; the GPS does not care
  o.gps_wander_sigma_m = 0;
  o.gps_white_sigma_m = 1.5;
  o.gps_outlier_probability = 0;
  o.gps_frozen_probability = 0;
  o.gps_static_hold = false;
  o.gps_dropout_start_fraction = -1;
  GpsErrors e = ParsedGpsErrors(Simulate(o));
  ASSERT_GT(e.east.size(), 1400u);
  EXPECT_NEAR(Std(e.east), 1.5, 0.15 * 1.5);
  EXPECT_NEAR(Std(e.north), 1.5, 0.15 * 1.5);
  EXPECT_NEAR(Mean(e.east), 0.0, 0.2);
  EXPECT_NEAR(Mean(e.latency), 0.19, 0.002);
  EXPECT_NEAR(Std(e.latency), 0.01, 0.003);

  // Wander alone: its sigma and its correlation time.
  o.gps_white_sigma_m = 0;
  o.gps_wander_sigma_m = 2.0;
  o.gps_wander_tau_s = 4.0;
  o.hdop_sigma = 0;  // errors divided by a constant HDOP
  const SimulatedDrive w = Simulate(o);
  std::vector<double> we;
  for (const TruthFix& f : w.fixes) we.push_back(f.error_east_m);
  EXPECT_NEAR(Std(we), 2.0, 0.15 * 2.0);
  double c1 = 0, c0 = 0;
  const double m = Mean(we);
  for (size_t i = 1; i < we.size(); ++i) c1 += (we[i] - m) * (we[i - 1] - m);
  for (double x : we) c0 += (x - m) * (x - m);
  EXPECT_NEAR(c1 / c0, std::exp(-1.0 / 4.0), 0.05);

  // Outliers: rate and size as configured.
  o.gps_wander_sigma_m = 0;
  o.gps_white_sigma_m = 0.3;
  o.gps_outlier_probability = 0.05;
  const SimulatedDrive out = Simulate(o);
  int n_out = 0;
  for (const TruthFix& f : out.fixes) {
    if (f.kind != FixKind::kOutlier) continue;
    ++n_out;
    const double mag = std::hypot(f.error_east_m, f.error_north_m);
    EXPECT_GT(mag, 15.0 - 3.0);
    EXPECT_LT(mag, 60.0 + 3.0);
  }
  EXPECT_NEAR(n_out, 0.05 * out.fixes.size(), 0.3 * 0.05 * out.fixes.size());
}

// Laps repeat the loop's corners, lights and hills, the loop sized to fill the duration.
TEST(SimulatorTest, LapsRepeatTheLoop) {
  SimulatorOptions one, three;
  one.duration_s = three.duration_s = 1800;
  three.laps = 3;
  const SimulationSummary a = Simulate(one).summary, b = Simulate(three).summary;
  EXPECT_TRUE(b.loop_complete);
  EXPECT_NEAR(b.duration_s, 1800.0, 1e-6);
  EXPECT_EQ(b.loop_turns, 3 * a.loop_turns + 2);  // and the two corners between laps
  EXPECT_EQ(b.light_stops, 3 * a.light_stops);
  EXPECT_LT(b.loop_scale, 0.5 * a.loop_scale);
  EXPECT_GT(b.max_grade_deg, 3.0);
}

TEST(SimulatorTest, DefaultDriveHasTheRequestedShape) {
  const SimulatedDrive sim = Simulate(SimulatorOptions{});
  const SimulationSummary& s = sim.summary;
  EXPECT_NEAR(s.duration_s, 600.0, 1e-6);
  EXPECT_EQ(sim.truth.size(), 24001u);
  EXPECT_TRUE(s.loop_complete);
  EXPECT_GE(s.loop_turns, 10);
  EXPECT_EQ(s.light_stops, 4);
  EXPECT_GE(s.stops, 6);
  EXPECT_LE(s.max_speed_m_s, 15.0 + 1e-9);
  EXPECT_GT(s.max_speed_m_s, 12.0);
  EXPECT_GT(s.max_grade_deg, 3.0);
  EXPECT_GT(s.distance_m, 2500.0);
  EXPECT_LT(s.end_to_start_m, 60.0);
  ASSERT_EQ(s.gps_dropouts_s.size(), 1u);
  EXPECT_NEAR(s.gps_dropouts_s[0].second - s.gps_dropouts_s[0].first, 35.0, 1e-9);
  // The circles: 5 x 360 degrees at about R = 25 m.
  const TruthEpoch* circ = nullptr;
  for (const TruthEpoch& e : sim.truth) {
    if (e.t_s < s.loop_start_s && std::fabs(e.yaw_rate_rad_s - 6.0 / 25.0) < 1e-9) circ = &e;
  }
  ASSERT_NE(circ, nullptr);
  EXPECT_NEAR(circ->speed_m_s / circ->yaw_rate_rad_s, 25.0, 1e-6);
  // Standing still at the start: gyro z noise as the datasheet plus idle vibration says.
  std::vector<double> gz, ax;
  for (size_t k = 0; k < 360; ++k) {
    gz.push_back(sim.drive.imu[k].gyro_rad_s.z());
    ax.push_back(sim.drive.imu[k].accel_m_s2.x());
  }
  const double gyro_white = 0.0035 * kDeg * std::sqrt(40.0);
  EXPECT_NEAR(Std(gz), std::hypot(gyro_white, 0.0005), 0.2 * std::hypot(gyro_white, 0.0005));
  EXPECT_NEAR(Std(ax), 0.04 / 1.02, 0.2 * 0.04);
  // Truth under the DESIGN keys.
  const nlohmann::json j = TruthToJson(sim, "x_trajectory.csv");
  EXPECT_EQ(j["trajectory_csv"], "x_trajectory.csv");
  EXPECT_DOUBLE_EQ(j["calibration"]["x_c_m"].get<double>(), 1.2);
  EXPECT_DOUBLE_EQ(j["calibration"]["gps_time_offset_s"].get<double>(), 0.19);
  EXPECT_DOUBLE_EQ(j["calibration"]["hard_iron_gauss"][2].get<double>(), -0.22);
  EXPECT_NEAR(j["calibration"]["gyro_bias_rad_s"].get<double>(), 0.0015, 5e-4);
  EXPECT_TRUE(j["noise"].contains("gps_white_sigma_m"));
}

TEST(SimulatorTest, TruthTrajectoryHasTheDesignColumns) {
  testing::TempDir dir;
  SimulatorOptions o = Short(60);
  o.truth_csv_rate_hz = 10;
  const SimulatedDrive sim = Simulate(o);
  ASSERT_TRUE(WriteSimulation(sim, dir.File("t.log"), dir.File("t.json")).ok());
  Trajectory t;
  ASSERT_TRUE(ReadTrajectoryCsv(dir.File("t_trajectory.csv"), &t).ok());
  EXPECT_EQ(t.rows.size(), 601u);
  ASSERT_FALSE(t.extra_columns.empty());
  EXPECT_EQ(t.extra_columns[0], "yaw_rate_rad_s");
  const TruthEpoch& e = sim.truth[40 * 30];
  EXPECT_NEAR(t.rows[10 * 30].time_s, e.t_s, 1e-6);
  EXPECT_NEAR(t.rows[10 * 30].speed_m_s, e.speed_m_s, 1e-4);
  EXPECT_NEAR(t.rows[10 * 30].extra[0], e.yaw_rate_rad_s, 1e-6);
  EXPECT_NEAR(t.rows[0].lat_deg, 42.3371, 1e-9);
  EXPECT_NEAR(t.rows[0].lon_deg, -71.0895, 1e-9);
}

// The command line, as the Done-when runs it: twice the same bytes, and `info` reads
// the log with no rejects.
TEST(SimulatorTest, SimulateCommandIsDeterministicAndInfoReadsIt) {
  testing::TempDir dir;
  const std::string bin = testing::NavfuseBinary();
  for (const char* name : {"a", "b"}) {
    std::string out;
    const std::string d = dir.path().string() + "/" + name;
    ASSERT_EQ(testing::RunCommand(bin + " simulate --seed 1 --duration 120 -o " + d + ".log" +
                                      " --truth " + d + ".json",
                                  &out),
              0)
        << out;
  }
  EXPECT_EQ(ReadAll(dir.File("a.log")), ReadAll(dir.File("b.log")));
  EXPECT_EQ(ReadAll(dir.File("a_trajectory.csv")), ReadAll(dir.File("b_trajectory.csv")));
  std::string info;
  ASSERT_EQ(testing::RunCommand(bin + " info " + dir.File("a.log"), &info), 0) << info;
  EXPECT_NE(info.find("rejected: 0"), std::string::npos) << info;
  EXPECT_NE(info.find("40.00 Hz"), std::string::npos) << info;
  std::string err;
  EXPECT_NE(testing::RunCommand(bin + " simulate -o " + dir.File("c.log") + " --truth " +
                                    dir.File("c.json") + " --hard-iron 1,2",
                                &err),
            0);
  EXPECT_NE(err.find("--hard-iron"), std::string::npos) << err;
}

// The drive handed back holds what its log holds: the receiver's speed and course only where
// $GPRMC is sent (the smoother uses them as velocity), none on a GGA-only puck.
TEST(SimulatorTest, GgaOnlyDriveHasNoReceiverVelocity) {
  for (bool rmc : {true, false}) {
    SimulatorOptions o = Short(120);
    o.gps_rmc = rmc;
    const SimulatedDrive sim = Simulate(o);
    size_t rmc_lines = 0, with_velocity = 0;
    for (const LogLine& l : sim.drive.lines) rmc_lines += l.text.find("RMC,") != std::string::npos;
    for (const GpsFix& f : sim.drive.gps) with_velocity += f.has_speed() && f.has_course();
    ASSERT_GT(sim.drive.gps.size(), 60u);
    if (rmc) {
      EXPECT_GE(rmc_lines, sim.drive.gps.size());
      EXPECT_EQ(with_velocity, sim.drive.gps.size());
    } else {
      EXPECT_EQ(rmc_lines, 0u);
      EXPECT_EQ(with_velocity, 0u);
    }
  }
}

TEST(SimulatorTest, ShortDurationCutsTheDrive) {
  const SimulatedDrive sim = Simulate(Short(60));
  EXPECT_FALSE(sim.summary.loop_complete);
  EXPECT_EQ(sim.truth.size(), 2401u);
  EXPECT_TRUE(CheckSimulatorOptions(Short(60)).empty());
  SimulatorOptions bad = Short(60);
  bad.soft_iron.setZero();
  EXPECT_FALSE(CheckSimulatorOptions(bad).empty());
}

}  // namespace
}  // namespace navfuse
