// The smoother as its steps, in the order they run (after Ceres' TrustRegionMinimizer::Minimize:
// the loop reads as named steps, the work is in the functions of the files included below).
#include "estimator/smoother/smoother.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "estimator/common/imu_rate.h"
#include "estimator/smoother/held_blocks.h"
#include "estimator/smoother/initial_state.h"
#include "estimator/smoother/knot_increments.h"
#include "estimator/smoother/marginals.h"
#include "estimator/smoother/noise_adaptation.h"
#include "estimator/smoother/prepared_drive.h"
#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother_internal.h"
#include "estimator/smoother/solution.h"
#include "estimator/smoother/solve.h"
#include "estimator/smoother/stops.h"

namespace navfuse {

using smoother::Built;
using smoother::Clock;
using smoother::Prepared;
using smoother::Seconds;
using smoother::State;

SmootherInput::SmootherInput() = default;
SmootherInput::~SmootherInput() = default;
SmootherInput::SmootherInput(SmootherInput&&) noexcept = default;
SmootherInput& SmootherInput::operator=(SmootherInput&&) noexcept = default;

SmootherInput PrepareSmootherInput(const Drive& drive, const SmootherOptions& options,
                                   const SmootherInput* like) {
  const auto t_start = Clock::now();
  SmootherInput in;
  // Knots and windows follow a sparse IMU (imu_rate_options.h); unchanged at 40 Hz.
  std::string rate_note;
  in.options = FollowImuRate(options, MeasureImuRate(drive.imu).median_interval_s, &rate_note);
  const SmootherOptions& o = in.options;
  auto t_step = Clock::now();
  in.prepared = std::make_unique<Prepared>();
  Prepared& p = *in.prepared;
  in.status = smoother::PrepareDrive(drive, o, &p);
  if (!in.status.ok()) return in;
  in.steps.Add("prepare", t_step);
  // Pre-integrate the IMU between knots, then find the stops.
  t_step = Clock::now();
  const Prepared* q = like && like->status.ok() ? like->prepared.get() : nullptr;
  if (q && q->num_knots == p.num_knots && q->dt == p.dt && smoother::SameSamples(q->imu, p.imu))
    p.inc = q->inc;
  else
    p.inc = smoother::IntegrateKnotIncrements(p.imu, p.num_knots, p.dt, o);
  in.steps.Add("knot_increments", t_step);
  t_step = Clock::now();
  smoother::FindStops(o, &p);
  smoother::HoldStops(o, &p);
  in.steps.Add("stops", t_step);
  in.notes = p.notes;
  if (!rate_note.empty()) in.notes.insert(in.notes.begin(), rate_note);
  in.seconds = Seconds(t_start);
  return in;
}

Status RunSmoother(const Drive& drive, const SmootherOptions& options, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result) {
  return RunSmoother(PrepareSmootherInput(drive, options), prior, initial, progress, result);
}

Status RunSmoother(SmootherInput input, const SmootherPrior* prior,
                   const SmootherInitialValues* initial, const SmootherProgressCallback& progress,
                   SmootherResult* result) {
  const auto t_start = Clock::now();
  *result = SmootherResult{};
  if (!input.status.ok()) return input.status;
  const SmootherOptions& o = input.options;
  Prepared& p = *input.prepared;
  StepTimes& steps = result->steps;
  steps = input.steps;
  result->notes = input.notes;
  Status st;
  // Initial values from the classical pipeline (DESIGN.md), filled by the job.
  const SmootherInitialValues* init =
      o.init.initialise_from_baseline && initial && initial->missing_note.empty() ? initial
                                                                                  : nullptr;
  if (o.init.initialise_from_baseline && initial && !init)
    result->notes.push_back(initial->missing_note);
  auto t_step = Clock::now();
  State s;
  smoother::InitialState(p, o, prior, init, &s, &result->notes);
  if (o.adapt.reject_mag_transients) {
    // Transients out before the first solve, against the initial values (the baseline's
    // heading and the linear calibration): no solve of its own.
    const std::string note = smoother::RejectMagTransients(o, s, &p);
    if (!note.empty()) result->notes.push_back(note);
  }
  {
    Calibration& c = result->initial;
    c.hard_iron_gauss = Eigen::Vector3d(s.hard_iron[0], s.hard_iron[1], s.hard_iron[2]);
    c.heading_offset_deg = s.heading_offset / kDeg;
    c.gyro_bias_rad_s = s.gyro_bias.empty() ? 0 : s.gyro_bias[0];
    c.x_c_m = s.x_c;
  }
  steps.Add("initial_state", t_step);

  // Build, solve, adapt the noise levels, and build and solve again while they move.
  const ceres::Solver::Options solver = smoother::CeresOptions(o);
  Built built;
  double tau_bracket = 0.0;
  const auto t_solve = Clock::now();
  SmootherOptions eff = o;  // o with the noise levels the data showed
  smoother::AdaptationState adapt(o);
  bool rebuild = true;
  smoother::SparseCholesky cholesky;  // its analysis serves every solve of one pattern
  for (int pass = 0; pass < o.solver.max_solves; ++pass) {
    const std::string n = std::to_string(pass + 1);
    if (rebuild) {
      t_step = Clock::now();
      built = smoother::BuildProblem(p, eff, prior, tau_bracket, &s);
      steps.Add("build_" + n, t_step);
    }
    if (built.gps_used == 0) return Status::Error("smoother: every GPS fix was left out");
    const bool adapting = adapt.Pending();
    t_step = Clock::now();
    st = smoother::Solve(solver, o, pass, adapting, progress, t_start, &cholesky, &built, result);
    if (!st.ok()) return st;
    steps.Add("solve_" + n, t_step);
    t_step = Clock::now();
    bool again = smoother::AdaptNoiseLevels(built, o, s, &p, &adapt, &eff, &result->notes);
    // The receiver velocity's time-offset step is first order (GpsVelocityFactor): re-bracket
    // where tau moved further than the option from the brackets, and whenever the noise levels
    // call for a re-solve anyway.
    if (std::abs(s.time_offset - tau_bracket) > o.adapt.time_offset_rebracket_s) again = true;
    if (again) tau_bracket = s.time_offset;
    if (!adapt.transients_checked && (again || adapting)) {
      // Solved again anyway: look for transients once more, in the smaller residuals of the
      // solution (the check before the solve had the initial values' larger ones).
      adapt.transients_checked = true;
      if (smoother::RecheckMagTransients(o, s, &p, &result->notes)) again = true;
    }
    // The early-stopped solve's problem is unchanged: it goes on to the full tolerance.
    rebuild = again;
    steps.Add("adapt_" + n, t_step);
    if (!again && !adapting) break;
  }
  smoother::SummariseSolve(p, o, eff, built, result);
  result->solve_s = Seconds(t_solve);

  // The solution, then its marginals.
  t_step = Clock::now();
  smoother::WriteSolution(p, o, s, result);
  if (o.hold.keep_values) result->state = std::make_shared<const State>(s);
  steps.Add("solution", t_step);
  const auto t_cov = Clock::now();
  smoother::Marginals marginals;
  if (smoother::ComputesMarginals(o)) {
    if (progress)
      progress({"covariance", result->iterations, result->final_cost, Seconds(t_start)});
    marginals.Compute(o, built, &cholesky);
  }
  smoother::ComputeCovariance(p, o, marginals, &s, result);
  smoother::ComputeTrajectorySigma(p, o, marginals, &s, result);
  steps.Add("marginals", t_cov);
  result->covariance_s = Seconds(t_cov);
  result->wall_s = input.seconds + Seconds(t_start);
  return Status::Ok();
}

Trajectory SmootherTrajectory(const SmootherResult& r) {
  Trajectory t;
  t.extra_columns = {"sigma_east_m",    "sigma_north_m",     "sigma_heading_deg",
                     "sigma_speed_m_s", "gyro_bias_rad_s",   "accel_bias_m_s2",
                     "stationary",      "field_along_gauss", "field_across_gauss",
                     "mag_used"};
  t.rows.reserve(r.knots.size());
  for (const SmootherKnot& k : r.knots) {
    TrajectoryRow row;
    row.time_s = k.t_s;
    const Eigen::Vector3d g = r.frame.ToGeodetic(Eigen::Vector3d(k.east_m, k.north_m, 0.0));
    row.lat_deg = g.x();
    row.lon_deg = g.y();
    row.east_m = k.east_m;
    row.north_m = k.north_m;
    row.heading_deg = k.heading_rad / kDeg;
    row.speed_m_s = k.speed_m_s;
    row.extra = {k.sigma_east_m,           k.sigma_north_m,     k.sigma_heading_rad / kDeg,
                 k.sigma_speed_m_s,        k.gyro_bias_rad_s,   k.accel_bias_m_s2,
                 k.stationary ? 1.0 : 0.0, k.field_along_gauss, k.field_across_gauss,
                 k.mag_used ? 1.0 : 0.0};
    t.rows.push_back(row);
  }
  return t;
}

namespace {
// Index i and fraction f with t between knots i and i+1 (clamped).
void KnotBracket(const SmootherResult& r, double t_s, size_t* i, double* f) {
  const auto& k = r.knots;
  if (k.size() < 2 || t_s <= k.front().t_s) {
    *i = 0;
    *f = 0;
    return;
  }
  if (t_s >= k.back().t_s) {
    *i = k.size() - 2;
    *f = 1;
    return;
  }
  const double dt = k[1].t_s - k[0].t_s;
  *i = std::min(k.size() - 2, static_cast<size_t>((t_s - k.front().t_s) / dt));
  *f = (t_s - k[*i].t_s) / dt;
}
}  // namespace

Eigen::Vector2d PositionAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  const auto& a = r.knots[i];
  const auto& b = r.knots[i + 1];
  return Eigen::Vector2d(a.east_m + f * (b.east_m - a.east_m),
                         a.north_m + f * (b.north_m - a.north_m));
}

double HeadingAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  return r.knots[i].heading_rad + f * (r.knots[i + 1].heading_rad - r.knots[i].heading_rad);
}

Eigen::Vector2d AntennaPositionAt(const SmootherResult& r, double t_s) {
  const double h = HeadingAt(r, t_s);
  return PositionAt(r, t_s) +
         r.calibration.gps_antenna_x_m * Eigen::Vector2d(std::sin(h), std::cos(h));
}

double MagnetometerKnotVariance(const SmootherOptions& o, double speed_m_s, double dt_s) {
  const double speed = std::max(o.noise.mag_min_speed_m_s, std::abs(speed_m_s));
  return o.noise.mag_sigma_1s_rad * o.noise.mag_sigma_1s_rad / dt_s *
         std::max(1.0, o.noise.mag_reference_speed_m_s / speed);
}

double SpeedAt(const SmootherResult& r, double t_s) {
  size_t i;
  double f;
  KnotBracket(r, t_s, &i, &f);
  return r.knots[i].speed_m_s + f * (r.knots[i + 1].speed_m_s - r.knots[i].speed_m_s);
}

}  // namespace navfuse
