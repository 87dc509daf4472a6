// Smoothing time and peak memory against drive length (simulated, 40 Hz IMU, 1 Hz GPS).
// Run from a Release build:  bench_smoother --benchmark_min_time=1
// Sizes run in increasing order; peak_rss_mb is the process's peak resident set after the run
// (simulation included), so it bounds the smoother's own footprint from above.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <map>

#include "estimator/jobs/initial_values.h"
#include "estimator/simulation/simulator.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {
namespace {

// laps 0: one loop stretched to the duration (its 11 turns and 4 stops stay, the straights
// grow); else that many laps of a loop sized to fit (turns and stops grow with the drive).
const SimulatedDrive& DriveOf(double duration_s, int laps = 0) {
  static std::map<std::pair<double, int>, SimulatedDrive> cache;
  const std::pair<double, int> key{duration_s, laps};
  auto it = cache.find(key);
  if (it == cache.end()) {
    cache.clear();  // keep one drive in memory at a time
    SimulatorOptions o;
    o.duration_s = duration_s;
    o.laps = std::max(1, laps);
    o.seed = 1;
    it = cache.emplace(key, Simulate(o)).first;
  }
  return it->second;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void BM_Smooth(benchmark::State& state, bool sigma, bool receiver_velocity = true,
               bool laps = false) {
  const double duration_s = static_cast<double>(state.range(0));
  // A lap of the 10-minute drive's loop every 10 minutes.
  const SimulatedDrive& sim =
      DriveOf(duration_s, laps ? std::max(1, static_cast<int>(std::lround(duration_s / 600))) : 0);
  SmootherOptions o;
  o.marginals.compute_covariance = sigma;
  o.marginals.compute_trajectory_sigma = sigma;
  o.model.use_gps_velocity = receiver_velocity;
  SmootherResult r;
  for (auto _ : state) {
    Status st = SmoothDrive(sim.drive, o, nullptr, nullptr, &r);
    if (!st.ok()) state.SkipWithError(st.message().c_str());
  }
  state.counters["drive_min"] = duration_s / 60.0;
  state.counters["iterations"] = r.iterations;
  state.counters["solve_s"] = r.solve_s;
  state.counters["covariance_s"] = r.covariance_s;
  state.counters["knots"] = static_cast<double>(r.knots.size());
  state.counters["peak_rss_mb"] = PeakRssMb();
}

void BM_SmoothWithSigma(benchmark::State& state) { BM_Smooth(state, true); }
void BM_SmoothNoSigma(benchmark::State& state) { BM_Smooth(state, false); }
// The same drive with its $GPRMC speed and course left out of the solve (as a GGA-only log).
void BM_SmoothNoSigmaNoReceiverVelocity(benchmark::State& state) { BM_Smooth(state, false, false); }
// Laps of the city loop instead of one stretched loop: the turns grow with the drive.
void BM_SmoothNoSigmaLaps(benchmark::State& state) { BM_Smooth(state, false, true, true); }

// 10 min, 30 min, 1 h and 2 h of driving, one run each (a run is seconds).
void DriveLengths(benchmark::internal::Benchmark* b) {
  b->Arg(600)->Arg(1800)->Arg(3600)->Arg(7200)->Unit(benchmark::kSecond)->Iterations(1);
}

BENCHMARK(BM_SmoothNoSigma)->Apply(DriveLengths);
BENCHMARK(BM_SmoothNoSigmaLaps)->Apply(DriveLengths);
BENCHMARK(BM_SmoothNoSigmaNoReceiverVelocity)->Arg(3600)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_SmoothWithSigma)->Apply(DriveLengths);

}  // namespace
}  // namespace navfuse

BENCHMARK_MAIN();
