// Fault injection on simulated drives (issue 8): what each estimator does with each defect.
//
// Drives: CleanOptions (default noise, none of the simulator's own defects), 300 s (5 circles,
// then the loop) unless said otherwise; faults go into the loop. "Reference" is the smoother
// on the same drive without the fault; "elsewhere" is more than 10 s from the injected span.
// Every estimator output checked is finite, or the call returned an error Status.
//
// clang-format off
// | fault | screening flag | expected behaviour |
// |---|---|---|
// | GPS jumps of 50, 120, 500 m (one fix) and 254 m (3 fixes) | gps_jump, one per jump, no other; the 6 fixes removed | screened smoother within 1 m of the reference elsewhere; unscreened smoother finite |
// | frozen GPS: one fix repeated for 60 s while driving | gps_frozen over >= 50 s, no other | screened smoother < 15 m RMS from truth inside the span, < 1 m from the reference elsewhere |
// | GPS dropout of 120 s (400 s drive) | gps_dropout of 120 +- 2 s, no other | smoother bridges it: < 30 m RMS from truth inside, < 3 m outside; baseline finite |
// | IMU gap of 5 s | imu_gap of 5 +- 0.2 s, no other (not bridged) | smoother converges, finite; on a straight and in a turn within 1 m of the reference elsewhere and heading within 2 deg of truth across the gap |
// | duplicated IMU lines (every 3rd for 30 s) | duplicate_time naming the count; repeats removed | the reader keeps every line and every sample; smoother within 0.2 m of the reference with or without screening |
// | out-of-order IMU lines (pairs swapped) | out_of_order over the span | the reader re-orders (time_backwards = pairs); smoother within 0.2 m |
// | receive clock jumps back 5 s | time_backwards ending at the step; later lines shifted back | every IMU sample back at its time (< 5 ms); smoother within 1 m of the reference; unscreened finite or an error |
// | magnetic spike of 0.5 G for 10 s on the loop | mag_disturbance covering the 10 s (< 14 s), no other | screened smoother heading RMS vs truth < 1 deg; baseline finite |
// | the same spike inside the circles | mag_disturbance over it | calibrate on the screened drive: horizontal hard iron within 0.005 G, soft iron within 1% of the clean calibration |
// | no circles | no_circles, no other | calibrate: error naming the circling; smoother and baseline run and are finite |
// | no GPS at all | no_gps, no other | smoother: error naming GPS; baseline (has_gps false) and calibrate finite |
// | the car never moves (120 s) | never_moves, no other | calibrate: error naming circling/turns; smoother speed under 0.2 m/s at every stationary knot, within 10 m of the start (at most the 6 unmarked end knots may drift), or an error; baseline finite or an error |
// | clean drives (2 seeds) | none | - |
// | simulator defaults (400 s) | gps_dropout over its 35 s dropout; every gps_jump one of its outliers; else only gps_frozen | - |
// | real drives (freecode23 town, shrirag10 drive.mat, makiseyuki) | under 5% of the drive flagged (no_circles aside), under 2% of fixes removed | - |
// clang-format on

#include "estimator/simulation/faults.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/recording.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/numeric.h"
#include "estimator/jobs/initial_values.h"
#include "estimator/screening/screening.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/smoother.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

SimulatorOptions Clean(uint64_t seed, double duration_s) {
  SimulatorOptions o;
  o.seed = seed;
  o.duration_s = duration_s;
  return CleanOptions(o);
}

SmootherOptions FastSmoother() {
  SmootherOptions o;
  o.marginals.compute_covariance = false;
  o.marginals.compute_trajectory_sigma = false;
  return o;
}

bool Finite(const Calibration& c) {
  return c.hard_iron_gauss.allFinite() && c.soft_iron.allFinite() &&
         std::isfinite(c.heading_offset_deg) && std::isfinite(c.gyro_bias_rad_s) &&
         std::isfinite(c.accel_bias_m_s2) && std::isfinite(c.velocity_scale) &&
         std::isfinite(c.x_c_m) && std::isfinite(c.gps_time_offset_s);
}

// No NaN or infinity in any value the smoother reports (sigma may be NaN where not computed,
// never infinite).
void ExpectFinite(const SmootherResult& r) {
  EXPECT_TRUE(Finite(r.calibration));
  EXPECT_FALSE(r.knots.empty());
  size_t bad = 0;
  for (const SmootherKnot& k : r.knots) {
    bad += !(std::isfinite(k.t_s) && std::isfinite(k.east_m) && std::isfinite(k.north_m) &&
             std::isfinite(k.heading_rad) && std::isfinite(k.speed_m_s) &&
             std::isfinite(k.gyro_bias_rad_s) && std::isfinite(k.accel_bias_m_s2));
    bad += std::isinf(k.sigma_east_m) || std::isinf(k.sigma_heading_rad);
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_TRUE(std::isfinite(r.horizontal_field_gauss));
  EXPECT_TRUE(std::isfinite(r.final_cost));
}

void ExpectFinite(const BaselineResult& r) {
  EXPECT_TRUE(Finite(r.calibration));
  size_t bad = 0;
  const BaselineSeries& s = r.series;
  for (size_t k = 0; k < s.t_s.size(); ++k) {
    bad += !(std::isfinite(s.filter_heading_rad[k]) && std::isfinite(s.gyro_heading_rad[k]) &&
             std::isfinite(s.speed_accel_m_s[k]));
  }
  EXPECT_EQ(bad, 0u) << "of " << s.t_s.size();
}

// The classical pipeline on drive d (no calibration): it runs, and all it returns is finite.
BaselineResult ExpectBaselineRunsFinite(const Drive& d) {
  BaselineResult b;
  const Status st = RunBaseline(d, Calibration(), FilterOptions(), &b);
  EXPECT_TRUE(st.ok()) << st.message();
  if (st.ok()) ExpectFinite(b);
  return b;
}

void ExpectFinite(const MagCalibrationResult& r) {
  EXPECT_TRUE(Finite(r.calibration));
  EXPECT_TRUE(r.sigma.hard_iron_gauss.allFinite());
  EXPECT_TRUE(std::isfinite(r.ellipse.field_gauss));
}

struct Span {
  double a, b;
};

bool Near(double t, const std::vector<Span>& spans, double margin) {
  for (const Span& s : spans)
    if (t > s.a - margin && t < s.b + margin) return true;
  return false;
}

// Largest horizontal distance between two solutions at the reference's knots, outside (or,
// inside = true, only inside) the spans widened by margin.
double MaxDifference(const SmootherResult& r, const SmootherResult& ref,
                     const std::vector<Span>& spans, double margin, bool inside = false) {
  double worst = 0;
  const double t0 = std::max(r.knots.front().t_s, ref.knots.front().t_s);
  const double t1 = std::min(r.knots.back().t_s, ref.knots.back().t_s);
  for (const SmootherKnot& k : ref.knots) {
    if (k.t_s < t0 || k.t_s > t1 || Near(k.t_s, spans, margin) != inside) continue;
    worst = std::max(worst, (PositionAt(r, k.t_s) - PositionAt(ref, k.t_s)).norm());
  }
  return worst;
}

// RMS position error against truth (rear axle) inside or outside the spans.
double RmsAgainstTruth(const SmootherResult& r, const SimulatedDrive& sim,
                       const std::vector<Span>& spans, bool inside) {
  double s2 = 0;
  size_t n = 0;
  for (const TruthEpoch& e : sim.truth) {
    if (e.t_s < r.knots.front().t_s || e.t_s > r.knots.back().t_s) continue;
    if (Near(e.t_s, spans, 0.0) != inside) continue;
    s2 += (PositionAt(r, e.t_s) - TruthEnu(e, r.frame)).squaredNorm();
    ++n;
  }
  return n ? std::sqrt(s2 / n) : kNaN;
}

double HeadingRmsDeg(const SmootherResult& r, const SimulatedDrive& sim) {
  double s2 = 0;
  size_t n = 0;
  for (const TruthEpoch& e : sim.truth) {
    if (e.t_s < r.knots.front().t_s || e.t_s > r.knots.back().t_s) continue;
    const double d = std::remainder(HeadingAt(r, e.t_s) - e.heading_rad, 2 * M_PI);
    s2 += d * d;
    ++n;
  }
  return std::sqrt(s2 / n) / kDeg;
}

std::vector<DataFlag> FlagsOf(const ScreenedDrive& s, const std::string& kind) {
  std::vector<DataFlag> out;
  for (const DataFlag& f : s.flags)
    if (f.kind == kind) out.push_back(f);
  return out;
}

std::string Describe(const std::vector<DataFlag>& flags) {
  std::string s;
  for (const DataFlag& f : flags) {
    char b[64];
    std::snprintf(b, sizeof b, " [%.1f, %.1f] ", f.t_begin_s, f.t_end_s);
    s += f.kind + b + f.detail + "\n";
  }
  return s;
}

bool Overlaps(const DataFlag& f, double a, double b) { return f.t_begin_s <= b && f.t_end_s >= a; }

ScreenedDrive Screen(const Drive& d) {
  ScreenedDrive s;
  EXPECT_TRUE(ScreenDrive(d, ScreeningOptions(), &s).ok());
  return s;
}

SmootherResult Smooth(const Drive& d) {
  SmootherResult r;
  const Status st = SmoothDrive(d, FastSmoother(), nullptr, nullptr, &r);
  EXPECT_TRUE(st.ok()) << st.message();
  if (st.ok()) ExpectFinite(r);
  return r;
}

// The clean 300 s drive and its smoother solution, shared by the tests.
struct Reference {
  SimulatedDrive sim;
  SmootherResult smooth;
  double loop_s = 0;  // loop start
};

const Reference& CleanReference() {
  static const Reference* ref = [] {
    auto* r = new Reference;
    r->sim = Simulate(Clean(11, 300));
    r->smooth = Smooth(r->sim.drive);
    r->loop_s = r->sim.summary.loop_start_s;
    return r;
  }();
  return *ref;
}

TEST(Screening, CleanDrivesRaiseNoFlag) {
  for (uint64_t seed : {11, 12}) {
    const SimulatedDrive sim = seed == 11 ? CleanReference().sim : Simulate(Clean(seed, 300));
    const ScreenedDrive s = Screen(sim.drive);
    EXPECT_TRUE(s.flags.empty()) << Describe(s.flags);
    EXPECT_EQ(s.drive.gps.size(), sim.drive.gps.size());
    EXPECT_EQ(s.drive.imu.size(), sim.drive.imu.size());
  }
}

TEST(Screening, SimulatorDefectsAreFlaggedAndOnlyThey) {
  SimulatorOptions o;
  o.seed = 13;
  o.duration_s = 400;
  const SimulatedDrive sim = Simulate(o);
  const ScreenedDrive s = Screen(sim.drive);
  std::printf("simulator defaults (%d outliers, %d frozen repeats):\n%s", sim.summary.gps_outliers,
              sim.summary.gps_frozen, Describe(s.flags).c_str());
  ASSERT_EQ(sim.summary.gps_dropouts_s.size(), 1u);
  const auto drop = FlagsOf(s, "gps_dropout");
  ASSERT_EQ(drop.size(), 1u) << Describe(s.flags);
  EXPECT_TRUE(
      Overlaps(drop[0], sim.summary.gps_dropouts_s[0].first, sim.summary.gps_dropouts_s[0].second));
  // Every fix screening calls a jump is one the simulator made an outlier.
  size_t removed_good = 0;
  for (const DataFlag& f : FlagsOf(s, "gps_jump")) {
    for (const TruthFix& tf : sim.fixes) {
      if (tf.receive_s >= f.t_begin_s - 1e-6 && tf.receive_s <= f.t_end_s + 1e-6)
        removed_good += tf.kind != FixKind::kOutlier;
    }
  }
  EXPECT_EQ(removed_good, 0u) << Describe(s.flags);
  for (const DataFlag& f : s.flags) {
    EXPECT_TRUE(f.kind == "gps_dropout" || f.kind == "gps_jump" || f.kind == "gps_frozen")
        << Describe(s.flags);
  }
}

TEST(Faults, GpsJumpsAreRemovedAndDoNotMoveTheTrajectoryElsewhere) {
  const Reference& ref = CleanReference();
  SimulatedDrive sim = ref.sim;
  const double t = ref.loop_s;
  std::vector<InjectedFault> inj = {
      InjectGpsJump(&sim.drive, t + 20.5, 1.0, {50, 0}),
      InjectGpsJump(&sim.drive, t + 50.5, 1.0, {0, -120}),
      InjectGpsJump(&sim.drive, t + 80.5, 3.0, {180, 180}),
      InjectGpsJump(&sim.drive, t + 120.5, 1.0, {-300, 400}),
  };
  std::vector<Span> spans;
  for (const InjectedFault& f : inj) {
    ASSERT_GE(f.count, 1u);
    spans.push_back({f.t_begin_s, f.t_end_s});
  }
  const ScreenedDrive s = Screen(sim.drive);
  const auto jumps = FlagsOf(s, "gps_jump");
  EXPECT_EQ(jumps.size(), inj.size()) << Describe(s.flags);
  for (const InjectedFault& f : inj) {
    EXPECT_TRUE(std::any_of(jumps.begin(), jumps.end(),
                            [&](const DataFlag& g) { return Overlaps(g, f.t_begin_s, f.t_end_s); }))
        << f.t_begin_s << "\n"
        << Describe(s.flags);
  }
  EXPECT_EQ(s.flags.size(), jumps.size()) << Describe(s.flags);
  EXPECT_EQ(s.drive.gps.size(), sim.drive.gps.size() - 6);

  const SmootherResult screened = Smooth(s.drive);
  const double elsewhere = MaxDifference(screened, ref.smooth, spans, 10.0);
  std::printf("gps jumps: screened smoother moves %.3f m elsewhere\n", elsewhere);
  EXPECT_LT(elsewhere, 1.0);
  const SmootherResult raw = Smooth(sim.drive);
  std::printf("gps jumps: unscreened smoother moves %.3f m elsewhere, %.3f m near\n",
              MaxDifference(raw, ref.smooth, spans, 10.0),
              MaxDifference(raw, ref.smooth, spans, 10.0, true));
}

TEST(Faults, FrozenGpsWhileDrivingIsRemovedAndBridged) {
  const Reference& ref = CleanReference();
  SimulatedDrive sim = ref.sim;
  const InjectedFault f = InjectFrozenGps(&sim.drive, ref.loop_s + 40, 60);
  ASSERT_GE(f.count, 55u);
  const ScreenedDrive s = Screen(sim.drive);
  const auto frozen = FlagsOf(s, "gps_frozen");
  ASSERT_EQ(frozen.size(), 1u) << Describe(s.flags);
  EXPECT_GE(frozen[0].t_end_s - frozen[0].t_begin_s, 50.0);
  EXPECT_TRUE(Overlaps(frozen[0], f.t_begin_s, f.t_end_s));
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const SmootherResult screened = Smooth(s.drive);
  const std::vector<Span> spans = {{f.t_begin_s, f.t_end_s}};
  const double inside = RmsAgainstTruth(screened, sim, spans, true);
  const double elsewhere = MaxDifference(screened, ref.smooth, spans, 10.0);
  std::printf("frozen gps: screened %.2f m RMS inside, moves %.3f m elsewhere\n", inside,
              elsewhere);
  EXPECT_LT(inside, 15.0);
  EXPECT_LT(elsewhere, 1.0);
  const SmootherResult raw = Smooth(sim.drive);
  std::printf("frozen gps: unscreened %.2f m RMS inside\n", RmsAgainstTruth(raw, sim, spans, true));
}

TEST(Faults, TwoMinuteGpsDropoutIsBridged) {
  SimulatedDrive sim = Simulate(Clean(14, 400));
  const SmootherResult ref = Smooth(sim.drive);
  const double t = sim.summary.loop_start_s + 30;
  const InjectedFault f = InjectGpsDropout(&sim.drive, t, 120);
  const ScreenedDrive s = Screen(sim.drive);
  const auto drop = FlagsOf(s, "gps_dropout");
  ASSERT_EQ(drop.size(), 1u) << Describe(s.flags);
  EXPECT_NEAR(drop[0].t_end_s - drop[0].t_begin_s, 120.0, 2.0);
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const SmootherResult r = Smooth(s.drive);
  const std::vector<Span> spans = {{f.t_begin_s, f.t_end_s}};
  const double inside = RmsAgainstTruth(r, sim, spans, true);
  const double outside = RmsAgainstTruth(r, sim, spans, false);
  std::printf("gps dropout 120 s: %.2f m RMS inside, %.2f m outside (clean: %.2f)\n", inside,
              outside, RmsAgainstTruth(ref, sim, spans, false));
  EXPECT_LT(inside, 30.0);
  EXPECT_LT(outside, 3.0);
  ExpectBaselineRunsFinite(s.drive);
}

// The smoother bridges the hole with kinematics and loose heading/speed random walks (it used
// to hold the samples at the gap's edges for 2.5 s each, which in a turn invented a turn and
// moved the whole solution 11.7 m through the GPS time offset). Screening only flags it.
TEST(Faults, ImuGapOfFiveSeconds) {
  const Reference& ref = CleanReference();
  for (const double offset_s : {40.0, 80.0}) {
    SimulatedDrive sim = ref.sim;
    const InjectedFault f = InjectImuGap(&sim.drive, ref.loop_s + offset_s, 5.0);
    double yaw_rate = 0;
    for (const TruthEpoch& e : sim.truth)
      if (e.t_s >= f.t_begin_s && e.t_s < f.t_end_s)
        yaw_rate = std::max(yaw_rate, std::fabs(e.yaw_rate_rad_s));
    const bool straight = yaw_rate < 0.01;
    ASSERT_EQ(straight, offset_s == 40.0) << yaw_rate;
    const ScreenedDrive s = Screen(sim.drive);
    const auto gaps = FlagsOf(s, "imu_gap");
    ASSERT_EQ(gaps.size(), 1u) << Describe(s.flags);
    EXPECT_NEAR(gaps[0].t_end_s - gaps[0].t_begin_s, 5.0, 0.2);
    EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
    const SmootherResult r = Smooth(s.drive);
    EXPECT_TRUE(r.converged) << r.termination;
    const std::vector<Span> spans = {{f.t_begin_s, f.t_end_s}};
    const double elsewhere = MaxDifference(r, ref.smooth, spans, 10.0);
    double worst_heading = 0;
    for (const TruthEpoch& e : sim.truth) {
      if (e.t_s < f.t_begin_s - 2 || e.t_s > f.t_end_s + 2) continue;
      worst_heading = std::max(
          worst_heading, std::fabs(std::remainder(HeadingAt(r, e.t_s) - e.heading_rad, 2 * M_PI)));
    }
    std::printf(
        "imu gap (%s): moves %.3f m elsewhere, heading within %.2f deg across, time "
        "offset %.3f s (reference %.3f)\n",
        straight ? "straight" : "in a turn", elsewhere, worst_heading / kDeg,
        r.calibration.gps_time_offset_s, ref.smooth.calibration.gps_time_offset_s);
    EXPECT_LT(elsewhere, 1.0);
    EXPECT_LT(worst_heading / kDeg, 2.0);
    ExpectBaselineRunsFinite(sim.drive);
  }
}

// The line-level faults are read back as a drive log would be: the reference is the clean
// drive read the same way (sentences round the numbers).
const Reference& RereadReference() {
  static const Reference* ref = [] {
    auto* r = new Reference;
    r->sim = CleanReference().sim;
    RebuildSamplesFromLines(&r->sim.drive);
    r->smooth = Smooth(r->sim.drive);
    r->loop_s = r->sim.summary.loop_start_s;
    return r;
  }();
  return *ref;
}

TEST(Faults, DuplicatedImuLinesAreKeptByTheReaderAndHarmless) {
  const Reference& ref = RereadReference();
  SimulatedDrive sim = CleanReference().sim;
  const size_t lines = sim.drive.lines.size();
  const InjectedFault f = InjectDuplicateLines(&sim.drive, ref.loop_s + 30, 30, 3);
  ASSERT_GT(f.count, 300u);
  EXPECT_EQ(sim.drive.lines.size(), lines + f.count);  // nothing lost, nothing merged
  EXPECT_EQ(sim.drive.imu.size(), ref.sim.drive.imu.size() + f.count);
  const ScreenedDrive s = Screen(sim.drive);
  const auto dup = FlagsOf(s, "duplicate_time");
  ASSERT_EQ(dup.size(), 1u) << Describe(s.flags);
  EXPECT_NE(dup[0].detail.find(std::to_string(f.count)), std::string::npos) << dup[0].detail;
  EXPECT_EQ(s.drive.imu.size(), ref.sim.drive.imu.size());
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const double d_screened = MaxDifference(Smooth(s.drive), ref.smooth, {}, 0);
  const double d_raw = MaxDifference(Smooth(sim.drive), ref.smooth, {}, 0);
  std::printf("duplicates: %.4f m screened, %.4f m unscreened\n", d_screened, d_raw);
  EXPECT_LT(d_screened, 0.2);
  EXPECT_LT(d_raw, 0.2);
}

TEST(Faults, OutOfOrderImuLinesAreReorderedAndHarmless) {
  const Reference& ref = RereadReference();
  SimulatedDrive sim = CleanReference().sim;
  const InjectedFault f = InjectOutOfOrderLines(&sim.drive, ref.loop_s + 30, 30, 10);
  ASSERT_GT(f.count, 50u);
  EXPECT_EQ(sim.drive.time_backwards, f.count);
  EXPECT_EQ(sim.drive.imu.size(), ref.sim.drive.imu.size());
  const ScreenedDrive s = Screen(sim.drive);
  const auto ooo = FlagsOf(s, "out_of_order");
  ASSERT_EQ(ooo.size(), 1u) << Describe(s.flags);
  EXPECT_TRUE(Overlaps(ooo[0], f.t_begin_s, f.t_end_s));
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const double d = MaxDifference(Smooth(s.drive), ref.smooth, {}, 0);
  std::printf("out of order: %.4f m\n", d);
  EXPECT_LT(d, 0.2);
}

TEST(Faults, ClockJumpBackIsRepairedFromTheArrivalOrder) {
  const Reference& ref = RereadReference();
  SimulatedDrive sim = CleanReference().sim;
  const double at = ref.loop_s + 60;
  const InjectedFault f = InjectClockJumpBack(&sim.drive, at, 5.0);
  EXPECT_GT(sim.drive.time_backwards, 0u);
  const ScreenedDrive s = Screen(sim.drive);
  const auto tb = FlagsOf(s, "time_backwards");
  ASSERT_EQ(tb.size(), 1u) << Describe(s.flags);
  EXPECT_NEAR(tb[0].t_end_s, at, 0.1);
  EXPECT_NE(tb[0].detail.find("stepped back"), std::string::npos) << tb[0].detail;
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  // Back in place: every IMU sample at its original receive time (within one jitter).
  ASSERT_EQ(s.drive.imu.size(), ref.sim.drive.imu.size());
  double worst_dt = 0;
  for (size_t i = 0; i < s.drive.imu.size(); ++i)
    worst_dt = std::max(worst_dt, std::fabs(s.drive.imu[i].t_s - ref.sim.drive.imu[i].t_s));
  EXPECT_LT(worst_dt, 0.005);
  const double d = MaxDifference(Smooth(s.drive), ref.smooth, {}, 0);
  std::printf("clock jump: repaired, %.4f m from the reference\n", d);
  EXPECT_LT(d, 1.0);
  // Unscreened: the two overlapping spans interleave; any answer must at least be finite.
  SmootherResult raw;
  const Status st = SmoothDrive(sim.drive, FastSmoother(), nullptr, nullptr, &raw);
  if (st.ok()) {
    ExpectFinite(raw);
    std::printf("clock jump: unscreened %.2f m from the reference near the jump\n",
                MaxDifference(raw, ref.smooth, {{f.t_begin_s, f.t_end_s}}, 10.0, true));
  } else {
    std::printf("clock jump: unscreened smoother refused: %s\n", st.message().c_str());
  }
}

TEST(Faults, MagneticSpikeIsFlaggedAndIgnored) {
  const Reference& ref = CleanReference();
  SimulatedDrive sim = ref.sim;
  const InjectedFault f =
      InjectMagDisturbance(&sim.drive, ref.loop_s + 50, 10.0, Eigen::Vector3d(0.3, -0.3, 0.25));
  const ScreenedDrive s = Screen(sim.drive);
  const auto mag = FlagsOf(s, "mag_disturbance");
  ASSERT_EQ(mag.size(), 1u) << Describe(s.flags);
  EXPECT_LE(mag[0].t_begin_s, f.t_begin_s + 0.1);
  EXPECT_GE(mag[0].t_end_s, f.t_end_s - 0.1);
  EXPECT_LT(mag[0].t_end_s - mag[0].t_begin_s, 14.0);
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const SmootherResult r = Smooth(s.drive);
  const double h = HeadingRmsDeg(r, sim), h_ref = HeadingRmsDeg(ref.smooth, sim);
  const SmootherResult raw = Smooth(sim.drive);
  std::printf("mag spike: heading RMS %.3f deg screened, %.3f unscreened, %.3f clean\n", h,
              HeadingRmsDeg(raw, sim), h_ref);
  EXPECT_LT(h, 1.0);
  ExpectBaselineRunsFinite(s.drive);
}

TEST(Faults, MagneticSpikeInTheCirclesDoesNotSpoilTheCalibration) {
  const Reference& ref = CleanReference();
  MagCalibrationResult clean;
  ASSERT_TRUE(CalibrateMagnetometer(ref.sim.drive, CalibrationOptions(), &clean).ok());
  SimulatedDrive sim = ref.sim;
  const double t = sim.drive.imu.front().t_s + 60;  // inside the circles
  const InjectedFault f =
      InjectMagDisturbance(&sim.drive, t, 10.0, Eigen::Vector3d(0.3, -0.3, 0.25));
  const ScreenedDrive s = Screen(sim.drive);
  const auto mag = FlagsOf(s, "mag_disturbance");
  ASSERT_EQ(mag.size(), 1u) << Describe(s.flags);
  EXPECT_TRUE(Overlaps(mag[0], f.t_begin_s, f.t_end_s));
  MagCalibrationResult c, raw;
  ASSERT_TRUE(CalibrateMagnetometer(s.drive, CalibrationOptions(), &c).ok());
  ExpectFinite(c);
  const double db =
      (c.calibration.hard_iron_gauss - clean.calibration.hard_iron_gauss).head<2>().norm();
  const double ds =
      (c.calibration.soft_iron - clean.calibration.soft_iron).topLeftCorner<2, 2>().norm() /
      clean.calibration.soft_iron.topLeftCorner<2, 2>().norm();
  const Status st = CalibrateMagnetometer(sim.drive, CalibrationOptions(), &raw);
  std::printf(
      "mag spike in circles: screened hard iron moves %.4f G, soft %.4f; unscreened: %s\n", db, ds,
      st.ok() ? std::to_string((raw.calibration.hard_iron_gauss - clean.calibration.hard_iron_gauss)
                                   .head<2>()
                                   .norm())
                    .c_str()
              : st.message().c_str());
  EXPECT_LT(db, 0.005);
  EXPECT_LT(ds, 0.01);
}

TEST(Faults, NoCircles) {
  const SimulatedDrive sim = Simulate(NoCirclesOptions(Clean(15, 300)));
  MagCalibrationResult c;
  const Status st = CalibrateMagnetometer(sim.drive, CalibrationOptions(), &c);
  ASSERT_FALSE(st.ok());
  std::printf("no circles: calibrate says: %s\n", st.message().c_str());
  EXPECT_NE(st.message().find("circl"), std::string::npos) << st.message();
  const ScreenedDrive s = Screen(sim.drive);
  EXPECT_EQ(FlagsOf(s, "no_circles").size(), 1u) << Describe(s.flags);
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  Smooth(sim.drive);
  ExpectBaselineRunsFinite(sim.drive);
}

TEST(Faults, NoGpsAtAll) {
  SimulatedDrive sim = CleanReference().sim;
  const InjectedFault f = RemoveAllGps(&sim.drive);
  EXPECT_GT(f.count, 250u);
  SmootherResult r;
  const Status st = SmoothDrive(sim.drive, FastSmoother(), nullptr, nullptr, &r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("GPS"), std::string::npos) << st.message();
  const ScreenedDrive s = Screen(sim.drive);
  EXPECT_EQ(FlagsOf(s, "no_gps").size(), 1u) << Describe(s.flags);
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  const BaselineResult b = ExpectBaselineRunsFinite(sim.drive);
  EXPECT_FALSE(b.has_gps);
  MagCalibrationResult c;
  ASSERT_TRUE(CalibrateMagnetometer(sim.drive, CalibrationOptions(), &c).ok());
  ExpectFinite(c);
}

TEST(Faults, CarThatNeverMoves) {
  const SimulatedDrive sim = Simulate(NeverMovingOptions(Clean(16, 120)));
  ASSERT_LT(sim.summary.distance_m, 0.01);
  MagCalibrationResult c;
  const Status st = CalibrateMagnetometer(sim.drive, CalibrationOptions(), &c);
  ASSERT_FALSE(st.ok());
  std::printf("never moves: calibrate says: %s\n", st.message().c_str());
  EXPECT_TRUE(st.message().find("circl") != std::string::npos ||
              st.message().find("turn") != std::string::npos)
      << st.message();
  const ScreenedDrive s = Screen(sim.drive);
  EXPECT_EQ(FlagsOf(s, "never_moves").size(), 1u) << Describe(s.flags);
  EXPECT_EQ(s.flags.size(), 1u) << Describe(s.flags);
  SmootherResult r;
  const Status sst = SmoothDrive(sim.drive, FastSmoother(), nullptr, nullptr, &r);
  if (sst.ok()) {
    ExpectFinite(r);
    // Smoother at commit a657503: the knots within half a stationary window of the ends were
    // not marked stationary, and with nothing observable their speed drifted (3.9 m/s); the
    // reworked smoother keeps them at rest. Every stationary knot must be at rest.
    double worst_v = 0, worst_p = 0;
    size_t fast_ends = 0;
    const Eigen::Vector2d p0 = TruthEnu(sim.truth.front(), r.frame);
    for (const SmootherKnot& k : r.knots) {
      worst_p = std::max(worst_p, (Eigen::Vector2d(k.east_m, k.north_m) - p0).norm());
      if (k.stationary) {
        worst_v = std::max(worst_v, std::fabs(k.speed_m_s));
      } else {
        fast_ends += std::fabs(k.speed_m_s) > 0.2;
      }
    }
    std::printf(
        "never moves: smoother |V| <= %.3f m/s at stationary knots, %zu end knots "
        "faster than 0.2 m/s, within %.2f m of the start\n",
        worst_v, fast_ends, worst_p);
    EXPECT_LT(worst_v, 0.2);
    EXPECT_LE(fast_ends, 6u);
    EXPECT_LT(worst_p, 10.0);
  } else {
    std::printf("never moves: smoother refused: %s\n", sst.message().c_str());
  }
  BaselineResult b;
  const Status bst = RunBaseline(sim.drive, Calibration(), FilterOptions(), &b);
  if (bst.ok()) ExpectFinite(b);
}

// Real drives: screening may flag what is really there, but not much of it.
TEST(Screening, RealDrivesRaiseFewFlags) {
  const std::vector<std::vector<std::string>> drives = {
      {"nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"},
      {"nu-f24-shrirag10/drive.mat"},
      {"nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"},
  };
  for (const auto& files : drives) {
    NAVFUSE_REQUIRE_DATASET(files[0]);
    std::vector<std::string> paths;
    for (const auto& f : files) paths.push_back(testing::SharedDataset(f));
    Drive d;
    ASSERT_TRUE(ReadRecordings(paths, ReadOptions(), &d).ok()) << files[0];
    const ScreenedDrive s = Screen(d);
    const double length = d.imu.back().t_s - d.imu.front().t_s;
    double flagged = 0;
    for (const DataFlag& f : s.flags)
      if (f.kind != "no_circles") flagged += f.t_end_s - f.t_begin_s;
    std::printf("%s (%.0f s, %zu fixes -> %zu):\n%s", files[0].c_str(), length, d.gps.size(),
                s.drive.gps.size(), Describe(s.flags).c_str());
    EXPECT_LT(flagged, 0.05 * length) << files[0];
    EXPECT_GT(s.drive.gps.size(), 0.98 * d.gps.size()) << files[0];
  }
}

TEST(Screening, FlagsToJsonHasTheFourKeys) {
  const std::vector<DataFlag> flags = {{"gps_jump", 1.5, 2.5, "2 fixes"}};
  const nlohmann::json j = FlagsToJson(flags);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["kind"], "gps_jump");
  EXPECT_DOUBLE_EQ(j[0]["t_begin_s"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j[0]["t_end_s"].get<double>(), 2.5);
  EXPECT_EQ(j[0]["detail"], "2 fixes");
}

TEST(Screening, DegenerateDrivesNeverCrash) {
  const SimulatedDrive sim = Simulate(Clean(17, 30));
  std::vector<Drive> drives;
  for (size_t n : {1, 2, 3, 50}) {
    Drive d;
    d.imu.assign(sim.drive.imu.begin(), sim.drive.imu.begin() + n);
    d.gps.assign(sim.drive.gps.begin(), sim.drive.gps.begin() + std::min<size_t>(n, 3));
    drives.push_back(d);
  }
  Drive same_time = sim.drive;
  for (ImuSample& s : same_time.imu) s.t_s = sim.drive.imu.front().t_s;
  drives.push_back(same_time);
  Drive nan = sim.drive;
  nan.imu[5].t_s = kNaN;
  nan.imu[6].mag_gauss.setConstant(kNaN);
  nan.imu[7].gyro_rad_s.setConstant(kNaN);
  nan.gps[2].lat_deg = kNaN;
  drives.push_back(nan);
  for (const Drive& d : drives) {
    ScreenedDrive s;
    ASSERT_TRUE(ScreenDrive(d, ScreeningOptions(), &s).ok());
    for (const DataFlag& f : s.flags) {
      EXPECT_TRUE(std::isfinite(f.t_begin_s) && std::isfinite(f.t_end_s)) << f.kind;
      EXPECT_LE(f.t_begin_s, f.t_end_s) << f.kind;
    }
    for (const ImuSample& x : s.drive.imu) EXPECT_TRUE(std::isfinite(x.t_s));
  }
}

TEST(Screening, DriveWithoutImuIsAnError) {
  Drive d;
  ScreenedDrive s;
  EXPECT_FALSE(ScreenDrive(d, ScreeningOptions(), &s).ok());
}

}  // namespace
}  // namespace navfuse
