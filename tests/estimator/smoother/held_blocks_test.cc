// SmootherHold: the outage re-solve with blocks (and stops) held at the full solve's values.
#include "estimator/smoother/held_blocks.h"

#include <gtest/gtest.h>

#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace {

using smoother::GlobalBlock;
using smoother::GlobalBlocks;
using smoother::InAny;
using smoother::State;

// A 300 s drive (one outage window) solved with every fix, shared by the tests.
struct Solved {
  Solved() {
    SimulatorOptions so;
    so.seed = 5;
    so.duration_s = 300;
    drive = Simulate(so).drive;
    o.marginals.compute_covariance = false;
    o.marginals.compute_trajectory_sigma = false;
    o.hold.keep_values = true;
    ok = SmoothDrive(drive, o, nullptr, nullptr, &full).ok();
  }
  OutageResult Outages(bool globals, bool biases, bool with_values = true) const {
    SmootherOptions h = o;
    if (with_values) h.hold.values = full.state;
    h.hold.globals = globals;
    h.hold.biases = biases;
    OutageResult out;
    EXPECT_TRUE(SmoothDriveOutages(drive, h, nullptr, OutageOptions(), {}, nullptr, &out).ok());
    return out;
  }
  Drive drive;
  SmootherOptions o;
  SmootherResult full;
  bool ok = false;
};

const Solved& Shared() {
  static const Solved s;
  return s;
}

// The number of global block values equal in a and b, and the number of values in all.
std::pair<int, int> EqualGlobals(const State& a, const State& b, const SmootherOptions& o) {
  State x = a, y = b;
  const std::vector<GlobalBlock> u = GlobalBlocks(&x, o), v = GlobalBlocks(&y, o);
  int equal = 0, all = 0;
  for (size_t i = 0; i < u.size(); ++i)
    for (int j = 0; j < u[i].size; ++j) {
      equal += u[i].values[j] == v[i].values[j];
      ++all;
    }
  return {equal, all};
}

TEST(HeldBlocks, ValuesAreKeptOnlyWhenAskedFor) {
  const Solved& s = Shared();
  ASSERT_TRUE(s.ok);
  ASSERT_TRUE(s.full.state);
  EXPECT_EQ(s.full.state->position.size(), s.full.knots.size());
  SmootherOptions o = s.o;
  o.hold.keep_values = false;
  SmootherResult r;
  ASSERT_TRUE(SmoothDrive(s.drive, o, nullptr, nullptr, &r).ok());
  EXPECT_FALSE(r.state);
  EXPECT_EQ(r.final_cost, s.full.final_cost);
}

TEST(HeldBlocks, HeldGlobalsAreExactlyTheFullSolvesAndTheBiasesStillMove) {
  const Solved& s = Shared();
  ASSERT_TRUE(s.ok);
  ASSERT_TRUE(s.full.state);
  const OutageResult out = s.Outages(true, false);
  const State& held = *out.solution.state;
  const State& full = *s.full.state;
  const auto [equal, all] = EqualGlobals(held, full, s.o);
  EXPECT_EQ(equal, all);
  EXPECT_NE(held.gyro_bias, full.gyro_bias);
  EXPECT_NE(held.accel_bias, full.accel_bias);
}

TEST(HeldBlocks, HeldBiasesAreExactlyTheFullSolvesWithTheWanderFreeInsideTheWindows) {
  const Solved& s = Shared();
  ASSERT_TRUE(s.ok);
  const OutageResult out = s.Outages(true, true);
  ASSERT_FALSE(out.windows.empty());
  const State& held = *out.solution.state;
  const State& full = *s.full.state;
  EXPECT_EQ(held.gyro_bias, full.gyro_bias);
  EXPECT_EQ(held.accel_bias, full.accel_bias);
  const double t0 = out.solution.knots.front().t_s;
  const double tw = s.o.knots.gps_wander_knot_interval_s;
  std::vector<std::pair<double, double>> windows;
  for (const OutageWindow& w : out.windows) windows.emplace_back(w.start_s, w.end_s);
  int inside = 0, inside_moved = 0;
  for (size_t i = 0; i < full.wander.size(); ++i) {
    if (!InAny(t0 + i * tw, windows)) {
      EXPECT_EQ(held.wander[i], full.wander[i]) << "wander knot " << i;
      continue;
    }
    ++inside;
    inside_moved += held.wander[i] != full.wander[i];
  }
  EXPECT_GT(inside, 5);
  EXPECT_GT(inside_moved, 0);
  // The trajectory is left to the data: through the window it is not the full solve's.
  EXPECT_NE(held.position, full.position);
}

TEST(HeldBlocks, NothingIsHeldWithoutValuesOrFlagsAndTheDefaultReSolveMovesTheGlobals) {
  const Solved& s = Shared();
  ASSERT_TRUE(s.ok);
  const OutageResult plain = s.Outages(false, false, false);
  const OutageResult unflagged = s.Outages(false, false);
  const OutageResult no_values = s.Outages(true, true, false);
  EXPECT_EQ(unflagged.rms_m, plain.rms_m);
  EXPECT_EQ(no_values.rms_m, plain.rms_m);
  EXPECT_EQ(unflagged.solution.state->position, plain.solution.state->position);
  const auto [equal, all] = EqualGlobals(*plain.solution.state, *s.full.state, s.o);
  EXPECT_LT(equal, all - 5);
}

TEST(HeldBlocks, HeldStopsReplaceTheOnesFound) {
  const Solved& s = Shared();
  ASSERT_TRUE(s.ok);
  ASSERT_GT(s.full.stationary_knots, 20u);
  std::vector<char> full_stops;
  for (const SmootherKnot& k : s.full.knots) full_stops.push_back(k.stationary);
  SmootherOptions h = s.o;
  h.hold.stationary.assign(full_stops.size(), 0);
  OutageResult none;
  ASSERT_TRUE(SmoothDriveOutages(s.drive, h, nullptr, OutageOptions(), {}, nullptr, &none).ok());
  EXPECT_EQ(none.solution.stationary_knots, 0u);
  h.hold.stationary = full_stops;
  h.hold.stationary[0] = !full_stops[0];
  OutageResult held;
  ASSERT_TRUE(SmoothDriveOutages(s.drive, h, nullptr, OutageOptions(), {}, nullptr, &held).ok());
  ASSERT_EQ(held.solution.knots.size(), full_stops.size());
  for (size_t k = 0; k < full_stops.size(); ++k)
    EXPECT_EQ(held.solution.knots[k].stationary, k == 0 ? !full_stops[0] : full_stops[k]) << k;
}

}  // namespace
}  // namespace navfuse
