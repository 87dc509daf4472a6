#include "estimator/classical/baseline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>

#include "drivers/recording.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "estimator/simulation/simulator.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

// Body-frame raw reading for a true magnetic heading, tilt and calibration: the inverse of
// corrected = S (m - b) followed by tilt compensation.
Eigen::Vector3d RawField(double mag_heading, double roll, double pitch, double b_h, double b_v,
                         const Calibration& cal) {
  Eigen::Vector3d level(b_h * std::cos(mag_heading), -b_h * std::sin(mag_heading), b_v);
  Eigen::Vector3d body = LevelRotation(roll, pitch).transpose() * level;
  return cal.hard_iron_gauss + cal.soft_iron.inverse() * body;
}

TEST(WrapAngleTest, Range) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.5 - 4 * kPi), -0.5, 1e-12);
}

TEST(MagneticHeadingTest, RecoversHeadingThroughTiltAndCalibration) {
  Calibration cal;
  cal.hard_iron_gauss = Eigen::Vector3d(0.25, -0.12, 0.3);
  cal.soft_iron << 1.1, 0.05, 0.0, 0.05, 0.92, 0.0, 0.0, 0.0, 1.0;
  for (double h : {-170.0, -90.0, -10.0, 0.0, 45.0, 135.0, 179.0}) {
    for (double roll : {-4.0, 0.0, 3.0}) {
      for (double pitch : {-5.7, 0.0, 2.0}) {
        Eigen::Vector3d m = RawField(h * kDeg, roll * kDeg, pitch * kDeg, 0.2, 0.45, cal);
        double field = 0;
        double got = MagneticHeading(m, roll * kDeg, pitch * kDeg, cal, &field);
        EXPECT_NEAR(WrapAngle(got - h * kDeg), 0.0, 1e-9) << h << " " << roll << " " << pitch;
        EXPECT_NEAR(field, 0.2, 1e-9);
      }
    }
  }
  // The seed's formula, written out, on the uncorrected vector gives the same angle.
  Eigen::Vector3d m(0.3, -0.1, 0.4);
  double phi = 0.05, th = -0.08;
  double seed = std::atan2(-m.y() * std::cos(phi) + m.z() * std::sin(phi),
                           m.x() * std::cos(th) + m.y() * std::sin(th) * std::sin(phi) +
                               m.z() * std::sin(th) * std::cos(phi));
  EXPECT_NEAR(MagneticHeading(m, phi, th, Calibration()), seed, 1e-12);
}

// Constant-rate turn, perfect magnetometer, gyro with a constant bias beta: the discrete filter
// settles at a lag of exactly beta * tau (e = (1-K)(e + beta dt) has the fixed point beta tau).
TEST(ComplementaryFilterTest, ConstantRateTurnBiasLagIsBetaTau) {
  const double dt = 0.025, rate = 0.3, beta = 0.002, fc = 0.02;
  const double tau = 1 / (2 * kPi * fc);
  std::vector<double> t, w, mag;
  for (int k = 0; k < 40 * 600; ++k) {
    t.push_back(1e9 + k * dt);
    w.push_back(rate + beta);
    mag.push_back(WrapAngle(0.7 + rate * k * dt));  // crosses +-pi many times
  }
  std::vector<double> out = ComplementaryFilter(t, w, mag, fc);
  // Independent closed form of the transient: e_k = beta tau + (e_0 - beta tau)(1-K)^k.
  const double K = dt / (tau + dt);
  double e0 = WrapAngle(out[0] - mag[0]);
  for (size_t k : {size_t(100), size_t(2000), size_t(10000), size_t(23999)}) {
    double expect = beta * tau + (e0 - beta * tau) * std::pow(1 - K, double(k));
    EXPECT_NEAR(WrapAngle(out[k] - mag[k]), expect, 1e-7) << k;
  }
  EXPECT_NEAR(WrapAngle(out.back() - mag.back()), beta * tau, 1e-6);
}

// Perfect gyro; the magnetometer steps by delta at t = T: the output follows
// delta (1 - (1-K)^(k - kT)) -- a first-order low-pass at the crossover.
TEST(ComplementaryFilterTest, MagnetometerStepIsLowPassed) {
  const double dt = 0.025, rate = -0.2, fc = 0.05, delta = 0.3;
  const double tau = 1 / (2 * kPi * fc);
  const double K = dt / (tau + dt);
  std::vector<double> t, w, mag, truth;
  const int k_step = 4000;
  for (int k = 0; k < 12000; ++k) {
    t.push_back(k * dt);
    w.push_back(rate);
    truth.push_back(WrapAngle(-2.0 + rate * k * dt));
    mag.push_back(WrapAngle(truth.back() + (k >= k_step ? delta : 0.0)));
  }
  std::vector<double> out = ComplementaryFilter(t, w, mag, fc);
  EXPECT_NEAR(WrapAngle(out[k_step - 1] - truth[k_step - 1]), 0.0, 1e-9);
  for (int m : {1, 10, 100, 1000, 7999}) {
    double expect = delta * (1 - std::pow(1 - K, m + 1));
    EXPECT_NEAR(WrapAngle(out[k_step + m] - truth[k_step + m]), expect, 1e-9) << m;
  }
}

// Perfect gyro on a constant-rate turn (the heading wraps every 21 s); the magnetometer carries
// a sinusoidal error A sin(w t). The filter error obeys e_k = (1-K) e_{k-1} + K m_k, so in steady
// state it is a sinusoid of amplitude A |H|, H = K / (1 - (1-K) exp(-i w dt)), lagging by arg H.
TEST(ComplementaryFilterTest, SinusoidalMagnetometerErrorIsAttenuatedByTheTransferFunction) {
  const double dt = 0.025, rate = 0.3, fc = 0.01, amp = 0.2, period_s = 40.0;
  const double tau = 1 / (2 * kPi * fc), K = dt / (tau + dt), w = 2 * kPi / period_s;
  const std::complex<double> h = K / (1.0 - (1.0 - K) * std::exp(std::complex<double>(0, -w * dt)));
  std::vector<double> t, rates, mag, truth;
  for (int k = 0; k < 40 * 400; ++k) {
    t.push_back(k * dt);
    rates.push_back(rate);
    truth.push_back(WrapAngle(1.0 + rate * k * dt));
    mag.push_back(WrapAngle(truth.back() + amp * std::sin(w * k * dt)));
  }
  std::vector<double> out = ComplementaryFilter(t, rates, mag, fc);
  // The start is the mean of (mag - rate integral) over the first tau: the transient decays as
  // (1-K)^k, below 1e-9 of the amplitude after 300 s.
  for (int k = 40 * 300; k < 40 * 400; k += 97) {
    double expect = amp * std::abs(h) * std::sin(w * k * dt + std::arg(h));
    EXPECT_NEAR(WrapAngle(out[k] - truth[k]), expect, 1e-6) << k;
  }
  EXPECT_LT(std::abs(h), 0.6);  // a real attenuation: 0.54 at 1/40 Hz through a 0.01 Hz crossover
}

// A constant-rate turn with the IMU pitched 5.7 deg and rolled 2 deg: the body rates of a pure
// yaw rate are p = -psi' sin(theta), q = psi' sin(phi) cos(theta), r = psi' cos(phi) cos(theta).
// The gyro heading must come out psi' t exactly; gyro z alone would be short by
// (1 - cos(phi) cos(theta)), 0.55% here (2 deg per turn).
TEST(BaselineTest, GyroHeadingIsTiltCompensated) {
  const double dt = 0.025, yaw_rate = 0.25, th = 5.7 * kDeg, ph = 2.0 * kDeg;
  Drive d;
  for (int k = 0; k < 40 * 120; ++k) {
    ImuSample im;
    im.t_s = 1.7e9 + k * dt;
    im.roll_rad = ph;
    im.pitch_rad = th;
    im.yaw_rad = WrapAngle(yaw_rate * k * dt);
    im.gyro_rad_s =
        Eigen::Vector3d(-yaw_rate * std::sin(th), yaw_rate * std::sin(ph) * std::cos(th),
                        yaw_rate * std::cos(ph) * std::cos(th));
    im.accel_m_s2 = Eigen::Vector3d(9.81 * std::sin(th), -9.81 * std::sin(ph) * std::cos(th),
                                    -9.81 * std::cos(ph) * std::cos(th));
    im.mag_gauss = Eigen::Vector3d(0.2 * std::cos(yaw_rate * k * dt), 0, 0.45);
    d.imu.push_back(im);
  }
  for (bool tilt : {true, false}) {
    FilterOptions opt;
    opt.tilt_compensated_rate = tilt;
    BaselineResult r;
    ASSERT_TRUE(RunBaseline(d, Calibration(), opt, &r).ok());
    const auto& g = r.series.gyro_heading_rad;
    double unwrapped = 0;
    for (size_t k = 1; k < g.size(); ++k) unwrapped += WrapAngle(g[k] - g[k - 1]);
    const double span = r.series.t_s.back() - r.series.t_s.front();
    const double expect = yaw_rate * span * (tilt ? 1.0 : std::cos(ph) * std::cos(th));
    EXPECT_NEAR(unwrapped, expect, 1e-6) << "tilt " << tilt;
  }
}

// A car on a circle of radius R (curvature constant), IMU x_c ahead of the rear axle:
// stop, speed up at 1 m/s^2, cruise, slow down, stop. Every quantity has a closed form:
// omega = V / R, a_x = V' - omega^2 x_c, a_y = omega V + omega' x_c, psi = psi0 + s / R.
struct TurnDrive {
  Drive drive;
  Calibration cal;
  std::vector<double> t, heading, speed;
  double x_c = 1.5, gyro_bias = 0.004, accel_bias = 0.05, declination_deg = -14.5;
};

TurnDrive MakeTurnDrive(uint64_t seed) {
  TurnDrive d;
  d.cal.hard_iron_gauss = Eigen::Vector3d(0.2, 0.1, -0.05);
  d.cal.soft_iron << 1.08, 0.04, 0, 0.04, 0.93, 0, 0, 0, 1;
  const double R = 120, dt = 0.025, t0 = 1.7e9, psi0 = 0.4;
  const double t_stop1 = 20, t_acc = 10, t_cruise = 70, t_dec = 10, t_stop2 = 20;
  const double total = t_stop1 + t_acc + t_cruise + t_dec + t_stop2;
  LocalFrame frame(42.337, -71.09, 10);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gn(0, 1);
  // Centre of the circle placing the start on the origin, heading psi0 (right turns).
  const double ce = R * std::cos(psi0), cn = -R * std::sin(psi0);
  double s = 0, v = 0;
  double next_gps = 0.3;
  for (int k = 0; t0 + k * dt <= t0 + total; ++k) {
    double tt = k * dt;
    double acc = 0;
    if (tt >= t_stop1 && tt < t_stop1 + t_acc) acc = 1.0;
    if (tt >= t_stop1 + t_acc + t_cruise && tt < t_stop1 + t_acc + t_cruise + t_dec) acc = -1.0;
    double omega = v / R, omega_dot = acc / R;
    double psi = psi0 + s / R;
    ImuSample im;
    im.t_s = t0 + tt;
    im.roll_rad = 0.01;
    im.pitch_rad = -0.02;
    im.yaw_rad = WrapAngle(psi - d.declination_deg * kDeg + 0.3);  // VN yaw, own offset
    // Turning about the vertical: the rate is along the body-frame vertical of the tilted IMU.
    im.gyro_rad_s =
        LevelRotation(im.roll_rad, im.pitch_rad).transpose() * Eigen::Vector3d(0, 0, omega) +
        Eigen::Vector3d(0, 0, d.gyro_bias + 0.002 * gn(rng));
    im.accel_m_s2 = Eigen::Vector3d(acc - omega * omega * d.x_c + d.accel_bias + 0.05 * gn(rng),
                                    omega * v + omega_dot * d.x_c + 0.05 * gn(rng), -9.81);
    im.mag_gauss =
        RawField(psi - d.declination_deg * kDeg, im.roll_rad, im.pitch_rad, 0.2, 0.45, d.cal) +
        Eigen::Vector3d(gn(rng), gn(rng), gn(rng)) * 0.002;
    d.drive.imu.push_back(im);
    d.t.push_back(im.t_s);
    d.heading.push_back(WrapAngle(psi));
    d.speed.push_back(v);
    if (tt >= next_gps) {
      next_gps += 1.0;
      // Centre of rotation position on the circle.
      double e = ce - R * std::cos(psi), n = cn + R * std::sin(psi);
      Eigen::Vector3d ll = frame.ToGeodetic(Eigen::Vector3d(e, n, 0));
      GpsFix f;
      f.t_s = im.t_s;
      f.utc_s = im.t_s;
      f.lat_deg = ll.x();
      f.lon_deg = ll.y();
      f.alt_m = 10;
      f.hdop = 1;
      d.drive.gps.push_back(f);
    }
    s += v * dt + 0.5 * acc * dt * dt;
    v += acc * dt;
  }
  return d;
}

TEST(BaselineTest, ConstantCurvatureDriveMatchesClosedForm) {
  TurnDrive d = MakeTurnDrive(3);
  BaselineResult r;
  FilterOptions opt;
  opt.x_c_min_yaw_accel_rad_s2 = 0.005;  // this drive's omega' is only 1/120 rad/s^2
  ASSERT_TRUE(RunBaseline(d.drive, d.cal, opt, &r).ok());
  const BaselineSeries& s = r.series;
  ASSERT_GT(s.t_s.size(), 5000u);
  EXPECT_EQ(r.stops, 2u);
  EXPECT_NEAR(r.calibration.gyro_bias_rad_s, d.gyro_bias, 2e-4);
  EXPECT_NEAR(r.calibration.accel_bias_m_s2, d.accel_bias, 0.01);
  // D from GPS course; heading against truth everywhere.
  EXPECT_NEAR(r.calibration.heading_offset_deg, d.declination_deg, 1.0);
  double sum2 = 0, sum2_v = 0;
  for (size_t k = 0; k < s.t_s.size(); ++k) {
    size_t i = std::min(d.t.size() - 1, size_t(std::lround((s.t_s[k] - d.t[0]) / 0.025)));
    sum2 += std::pow(WrapAngle(s.filter_heading_rad[k] - d.heading[i]), 2);
    sum2_v += std::pow(s.speed_accel_m_s[k] - d.speed[i], 2);
  }
  double rms_deg = std::sqrt(sum2 / s.t_s.size()) / kDeg;
  EXPECT_LT(rms_deg, 1.0);
  EXPECT_LT(std::sqrt(sum2_v / s.t_s.size()), 0.4);
  ASSERT_TRUE(r.heading_errors.count("filter"));
  EXPECT_LT(r.heading_errors["filter"].rms_deg, 1.5);
  EXPECT_LT(r.heading_errors["calibrated_mag"].rms_deg, 1.5);
  EXPECT_LT(r.heading_errors["gyro"].rms_deg, 1.5);
  EXPECT_GT(r.heading_errors["raw_mag"].rms_deg, 5.0);
  EXPECT_NEAR(r.heading_errors["vn100_yaw"].offset_deg, -d.declination_deg + 0.3 / kDeg, 1.0);
  // Lateral: a_y = omega V + omega' x_c, so gain 1 and x_c recovered.
  EXPECT_GT(r.lateral.correlation, 0.98);
  EXPECT_NEAR(r.lateral.gain, 1.0, 0.05);
  EXPECT_NEAR(r.lateral.x_c_m, d.x_c, 0.4);
  EXPECT_NEAR(r.lateral.x_c_ratio_mean_m, d.x_c, 0.6);
  // Dead reckoning with GPS speed stays within metres over the 600 m.
  EXPECT_LT(r.dr_gps_speed.at_end_m, 10.0);
  EXPECT_GT(r.dr_gps_speed.distance_m, 500.0);
  EXPECT_LT(r.dr_accel.at_end_m, 40.0);
}

TEST(BaselineTest, RejectsTooShortInput) {
  Drive d;
  d.imu.resize(10);
  BaselineResult r;
  EXPECT_FALSE(RunBaseline(d, Calibration(), FilterOptions(), &r).ok());
}

TEST(HeadingErrorTest, AxleCourseRemovesTheAntennaLeadAndTheTimeOffset) {
  // A car weaving, 10 m/s: heading 0.3 sin(0.2 t) rad, yaw rate 0.06 cos(0.2 t). Its
  // antenna 1.5 m ahead moves atan(omega x_a / V) right of the heading, and each fix is logged
  // 0.4 s after it was taken. Against this course the true heading is off by up to 1.6 deg;
  // with the lead and the offset taken out, by nothing.
  const double x_a = 1.5, tau = 0.4, v = 10.0;
  auto psi = [](double t) { return 0.3 * std::sin(0.2 * t); };
  auto omega = [](double t) { return 0.06 * std::cos(0.2 * t); };
  std::vector<double> t_s, heading;
  AxleCourse axle;
  axle.time_offset_s = tau;
  axle.antenna_x_m = x_a;
  for (double t = 0; t <= 120.0; t += 0.05) {
    t_s.push_back(t);
    heading.push_back(psi(t));
    axle.rate_t_s.push_back(t);
    axle.rate_rad_s.push_back(omega(t));
  }
  GpsSeries gps;
  for (double t = 2.0; t <= 118.0; t += 1.0) {
    gps.t_s.push_back(t);
    gps.speed_m_s.push_back(v);
    gps.course_rad.push_back(psi(t - tau) + std::atan2(omega(t - tau) * x_a, v));
  }
  const HeadingError plain = HeadingErrorAgainstCourse(t_s, heading, gps, 1.0);
  const HeadingError at_axle = HeadingErrorAgainstAxleCourse(t_s, heading, gps, 1.0, axle);
  EXPECT_EQ(plain.count, gps.t_s.size());
  EXPECT_EQ(at_axle.count, gps.t_s.size());
  EXPECT_GT(plain.rms_deg, 0.5);
  EXPECT_LT(at_axle.rms_deg, 0.01);
  // Only the lead, or only the offset, taken out: each leaves part.
  AxleCourse no_arm = axle, no_offset = axle;
  no_arm.antenna_x_m = 0.0;
  no_offset.time_offset_s = 0.0;
  EXPECT_GT(HeadingErrorAgainstAxleCourse(t_s, heading, gps, 1.0, no_arm).rms_deg, 0.2);
  EXPECT_GT(HeadingErrorAgainstAxleCourse(t_s, heading, gps, 1.0, no_offset).rms_deg, 0.2);
}

// Relative Frobenius error of the horizontal 2x2 blocks, each normalised to det 1.
double HorizontalSoftIronError(const Eigen::Matrix3d& est, const Eigen::Matrix3d& truth) {
  Eigen::Matrix2d a = est.topLeftCorner<2, 2>(), b = truth.topLeftCorner<2, 2>();
  a /= std::sqrt(std::abs(a.determinant()));
  b /= std::sqrt(std::abs(b.determinant()));
  return (a - b).norm() / b.norm();
}

// Simulated drives (circles, then a city loop) with truth: calibrate on the drive's own circles,
// then filter it.
// GPS ends 21 m from where it started (a drive ended down the road): a track that follows GPS
// has no end-to-start error, and one that returns to its start is wrong by 21 m.
TEST(EndToStartTest, MeasuredAgainstWhereGpsEndsNotAgainstTheStart) {
  GpsSeries gps;
  std::vector<double> t, e_follow, n_follow, e_closed, n_closed;
  for (int i = 0; i <= 100; ++i) {
    const double a = 2 * kPi * i / 100.0;
    gps.t_s.push_back(1000.0 + i);
    // A circle of 100 m radius, its end moved 21 m east of its start.
    gps.east_m.push_back(100 * std::sin(a) + 0.21 * i);
    gps.north_m.push_back(100 * (1 - std::cos(a)));
    t.push_back(1000.0 + i);
    // The same track 5 m off (an origin error does not count), and the closed circle.
    e_follow.push_back(gps.east_m.back() + 5);
    n_follow.push_back(gps.north_m.back() - 5);
    e_closed.push_back(100 * std::sin(a));
    n_closed.push_back(100 * (1 - std::cos(a)));
  }
  EXPECT_NEAR(GpsEndToStartDistance(gps), 21.0, 1e-9);
  EXPECT_NEAR(EndToStartErrorAgainstGps(t, e_follow, n_follow, gps), 0.0, 1e-9);
  EXPECT_NEAR(EndToStartErrorAgainstGps(t, e_closed, n_closed, gps), 21.0, 1e-9);
  // A track that starts late (NaN before alignment) is held against GPS over its own span.
  for (int i = 0; i < 50; ++i) e_follow[i] = kNaN;
  EXPECT_NEAR(EndToStartErrorAgainstGps(t, e_follow, n_follow, gps), 0.0, 1e-9);
  // Fewer than two fixes in its span: no number.
  EXPECT_TRUE(std::isnan(EndToStartErrorAgainstGps({0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}, gps)));
}

TEST(SimulatedDriveTest, CalibrateAndFilterAgainstTruth) {
  for (uint64_t seed : {1, 2, 3}) {
    SimulatorOptions o;
    o.seed = seed;
    SimulatedDrive sim = Simulate(o);
    ASSERT_GT(sim.drive.imu.size(), 1000u);
    CalibrationOptions copt;
    copt.bootstrap_samples = 40;
    copt.inclination_deg = o.inclination_deg;  // the dip is an input of the fit, not a result
    MagCalibrationResult mr;
    Status st = CalibrateMagnetometer(sim.drive, copt, &mr);
    ASSERT_TRUE(st.ok()) << st.message();
    const Calibration& truth = sim.calibration;
    Eigen::Vector2d db = (mr.calibration.hard_iron_gauss - truth.hard_iron_gauss).head<2>();
    double ds = HorizontalSoftIronError(mr.calibration.soft_iron, truth.soft_iron);
    // What the circles determine is the level-ground centre: truth b plus the soft iron's
    // horizontal-vertical coupling (S^-1)_hz B_z (zero in the default simulator, see
    // simulator.h; mag_calibration_test has a case with it). Levelled by the gyro, the VN-100's
    // accelerometer tilt does not leak into it.
    const double b_z = o.field_gauss * std::sin(o.inclination_deg * kDeg);
    const Eigen::Matrix3d m_inv = truth.soft_iron.inverse();
    const Eigen::Vector2d effective =
        truth.hard_iron_gauss.head<2>() + m_inv.block<2, 1>(0, 2) * b_z;
    const Eigen::Vector2d de = mr.calibration.hard_iron_gauss.head<2>() - effective;
    std::printf(
        "seed %d: hard iron xy error %.4f %.4f G vs level-ground centre, %.4f %.4f G vs truth b; "
        "soft iron %.2f%%\n",
        int(seed), de.x(), de.y(), db.x(), db.y(), 100 * ds);
    EXPECT_LT(de.cwiseAbs().maxCoeff(), 0.005) << "seed " << seed;
    EXPECT_LT(ds, 0.02) << "seed " << seed;

    BaselineResult br;
    st = RunBaseline(sim.drive, mr.calibration, FilterOptions(), &br);
    ASSERT_TRUE(st.ok()) << st.message();
    // Heading against truth (truth epochs are sampling times; receive jitter is ms).
    std::vector<double> tt, th;
    for (const TruthEpoch& e : sim.truth) {
      tt.push_back(e.t_s);
      th.push_back(e.heading_rad);
    }
    double sum2 = 0;
    size_t cnt = 0;
    for (size_t k = 0; k < br.series.t_s.size(); ++k) {
      auto it = std::lower_bound(tt.begin(), tt.end(), br.series.t_s[k]);
      if (it == tt.begin() || it == tt.end()) continue;
      size_t i = size_t(it - tt.begin());
      double f = (br.series.t_s[k] - tt[i - 1]) / (tt[i] - tt[i - 1]);
      double truth_h = th[i - 1] + f * (th[i] - th[i - 1]);
      sum2 += std::pow(WrapAngle(br.series.filter_heading_rad[k] - truth_h), 2);
      ++cnt;
    }
    double rms = std::sqrt(sum2 / cnt) / kDeg;
    std::printf(
        "seed %d: filter heading RMS vs truth %.2f deg; vs GPS course: raw %.1f cal %.1f "
        "filter %.1f\n",
        int(seed), rms, br.heading_errors["raw_mag"].rms_deg,
        br.heading_errors["calibrated_mag"].rms_deg, br.heading_errors["filter"].rms_deg);
    EXPECT_LE(rms, 3.0) << "seed " << seed;
    EXPECT_NEAR(br.calibration.heading_offset_deg, truth.heading_offset_deg, 3.0);
  }
}

// The real recordings with circles and a drive (../shared/datasets): calibrate on the circles,
// filter the drive; calibrated magnetometer and filter beat the raw magnetometer.
struct RealCase {
  const char* name;
  std::vector<std::string> circles, drive;
};

TEST(RealDatasetTest, CalibrateOnCirclesFilterDrive) {
  const std::vector<RealCase> cases = {
      {"nu-s24-freecode23",
       {"nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"},
       {"nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"}},
      {"nu-f24-shrirag10", {"nu-f24-shrirag10/circles.mat"}, {"nu-f24-shrirag10/drive.mat"}},
      {"nu-s19-makiseyuki",
       {"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"},
       {"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"}},
      {"nu-f22-rahulkumar",
       {"nu-f22-rahulkumar/imucircle1.mat"},
       {"nu-f22-rahulkumar/imudriving1.mat", "nu-f22-rahulkumar/gpsdriving1.mat"}},
  };
  if (!testing::SharedDatasetsPresent()) GTEST_SKIP() << "../shared/datasets absent";
  int ran = 0;
  for (const RealCase& c : cases) {
    SCOPED_TRACE(c.name);
    auto full = [](const std::vector<std::string>& rel) {
      std::vector<std::string> out;
      for (const auto& r : rel) out.push_back(testing::SharedDataset(r));
      return out;
    };
    Drive circles, drive;
    Status st = ReadRecordings(full(c.circles), ReadOptions(), &circles);
    ASSERT_TRUE(st.ok()) << st.message();
    st = ReadRecordings(full(c.drive), ReadOptions(), &drive);
    ASSERT_TRUE(st.ok()) << st.message();
    CalibrationOptions copt;
    copt.bootstrap_samples = 40;
    MagCalibrationResult mr;
    st = CalibrateMagnetometer(circles, copt, &mr);
    ASSERT_TRUE(st.ok()) << st.message();
    BaselineResult br;
    st = RunBaseline(drive, mr.calibration, FilterOptions(), &br);
    ASSERT_TRUE(st.ok()) << st.message();
    // The readers settle a longitude sign a bare matrix lost: the GPS track turns with the gyro.
    EXPECT_GT(br.course_turn_correlation, 0.5);
    const auto& e = br.heading_errors;
    ASSERT_TRUE(e.count("raw_mag") && e.count("calibrated_mag") && e.count("filter"));
    std::printf(
        "%s: heading RMS vs GPS course: raw %.1f, calibrated %.1f, gyro %.1f, filter "
        "%.1f deg\n",
        c.name, e.at("raw_mag").rms_deg, e.at("calibrated_mag").rms_deg, e.at("gyro").rms_deg,
        e.at("filter").rms_deg);
    EXPECT_GT(e.at("raw_mag").count, 100u);
    EXPECT_LT(e.at("calibrated_mag").rms_deg, e.at("raw_mag").rms_deg);
    EXPECT_LT(e.at("filter").rms_deg, e.at("raw_mag").rms_deg);
    EXPECT_LT(e.at("filter").rms_deg, 8.0);
    EXPECT_GT(br.lateral.correlation, 0.8);
    ++ran;
  }
  EXPECT_EQ(ran, static_cast<int>(cases.size()));
}

}  // namespace
}  // namespace navfuse
