// The smoother on one real recording, with the numbers issue 6 judges real drives by:
//   smoother_real RECORDING...
// heading RMS against GPS course (smoother, complementary filter, gyro, VN-100's own yaw; the
// filter is run with the circles calibration found in the recording, as `navfuse smooth` does)
// and the 60 s every 180 s GPS-outage position RMS (smoother vs baseline dead reckoning);
// then how far the GPS course leads the smoother's heading in turns (PrintAntennaLead), and
// with --halves 1 how the two halves of the drive, smoothed alone, agree (PrintHalves); with
// --oracle-globals 1, --oracle-biases 1, --oracle-stops 1, --oracle-all 1 the outage figure with
// the full solve's global blocks, bias knots or stops held, beside the floor the fixes set
// (PrintOracle); with --oracle-hold NAME,... the named global blocks alone held; with --windows 1
// each outage window's figure beside its fixes' floor (PrintOutageWindows).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "drivers/format.h"
#include "drivers/recording.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/jobs/initial_values.h"
#include "estimator/smoother/smoother.h"

using namespace navfuse;

namespace {

size_t OutageFixes(const OutageResult& out) {
  size_t n = 0;
  for (const OutageWindow& w : out.windows) n += w.fixes;
  return n;
}

// The full solution (GPS kept) minus the fixes an outage run removed, squared and summed over
// them (n of them): the fixes' own error against a smooth track, a floor under the outage RMS.
double FloorSum2(const Drive& drive, const SmootherResult& full, const OutageResult& out,
                 size_t* n) {
  const double tau = full.calibration.gps_time_offset_s;
  double sum2 = 0;
  *n = 0;
  for (const OutageWindow& w : out.windows)
    for (const GpsFix& f : drive.gps) {
      if (!std::isfinite(f.t_s) || f.t_s < w.start_s || f.t_s > w.end_s) continue;
      const Eigen::Vector2d z = full.frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
      sum2 += (AntennaPositionAt(full, f.t_s - tau) - z).squaredNorm();
      ++*n;
    }
  return sum2;
}

// Where the outage error comes from, over every removed fix: the outage solution minus the fix,
// split along and across the full solution's heading; the full solution (GPS kept) minus the
// same fixes (the floor the fixes' own error sets); and the outage solution minus the full one.
void PrintOutageSplit(const Drive& drive, const SmootherResult& full, const OutageResult& out) {
  const SmootherResult& sol = out.solution;
  const double tau = sol.calibration.gps_time_offset_s;
  double along2 = 0, across2 = 0, floor2 = 0, diff2 = 0;
  size_t n = 0;
  for (const OutageWindow& w : out.windows)
    for (const GpsFix& f : drive.gps) {
      if (!std::isfinite(f.t_s) || f.t_s < w.start_s || f.t_s > w.end_s) continue;
      const Eigen::Vector2d z = sol.frame.ToEnu(f.lat_deg, f.lon_deg, 0.0).head<2>();
      const Eigen::Vector2d e = AntennaPositionAt(sol, f.t_s - tau) - z;
      const double h = HeadingAt(full, f.t_s - tau);
      const Eigen::Vector2d u(std::sin(h), std::cos(h));  // east, north
      along2 += std::pow(e.dot(u), 2);
      across2 += std::pow(e.x() * u.y() - e.y() * u.x(), 2);
      const double ft = full.calibration.gps_time_offset_s;
      floor2 += (AntennaPositionAt(full, f.t_s - ft) - z).squaredNorm();
      diff2 +=
          (AntennaPositionAt(sol, f.t_s - tau) - AntennaPositionAt(full, f.t_s - ft)).squaredNorm();
      ++n;
    }
  if (n == 0) return;
  std::printf(
      "  outage split (%zu fixes): along %.2f m, across %.2f m; full solution vs the fixes "
      "%.2f m; outage vs full solution %.2f m\n",
      n, std::sqrt(along2 / n), std::sqrt(across2 / n), std::sqrt(floor2 / n),
      std::sqrt(diff2 / n));
}

// Each window of `out`: its start from the drive's start, fixes, GPS path length, the outage
// solution's RMS and largest error against the removed fixes, and the full solution's RMS against
// the same fixes (the part of the window's figure the fixes' own error sets).
void PrintOutageWindows(const Drive& drive, const SmootherResult& full, const OutageResult& out) {
  const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
  for (const OutageWindow& w : out.windows) {
    OutageResult one;
    one.windows.push_back(w);
    size_t n = 0;
    const double floor2 = FloorSum2(drive, full, one, &n);
    std::printf(
        "  window %6.0f-%6.0f s: %3zu fixes over %6.0f m, RMS %5.2f m (max %5.1f), full "
        "solution vs the fixes %5.2f m; %3zu trusted, RMS %5.2f m\n",
        w.start_s - t0, w.end_s - t0, w.fixes, w.distance_m, w.rms_m, w.max_m,
        n ? std::sqrt(floor2 / n) : kNaN, w.trusted_fixes, w.trusted_rms_m);
  }
}

// Knots inside the windows whose stop flag the outage re-solve sets otherwise than the full
// solve: *stood the ones it takes for a stop and the full solve does not, *moved the others
// (without the fixes the stops are found from the IMU alone, stops.cc).
void StopsOnlyWithoutFixes(const SmootherResult& full, const OutageResult& out, int* stood,
                           int* moved) {
  *stood = *moved = 0;
  const size_t k_end = std::min(full.knots.size(), out.solution.knots.size());
  for (const OutageWindow& w : out.windows)
    for (size_t k = 0; k < k_end; ++k) {
      const SmootherKnot& a = out.solution.knots[k];
      if (a.t_s < w.start_s || a.t_s > w.end_s || a.stationary == full.knots[k].stationary)
        continue;
      ++*(a.stationary ? stood : moved);
    }
}

// The outage figure at `phases` phases of the period (OutageOptions::offset_s = i P / phases),
// each phase's RMS and their pooled RMS over every removed fix: one phase's few windows make a
// noisy figure. Beside each, the knots whose stop flag differs from the full solve's
// (StopsOnlyWithoutFixes: +stood -moved). Then the same against the fixes the altitude check
// trusts (OutageResult::trusted_rms_m).
void PrintOutagePhases(const Drive& drive, const SmootherOptions& o, const DeadReckoningTrack& dr,
                       int phases, const SmootherResult& full, const OutageResult& first) {
  double sum2 = 0, tsum2 = 0;
  size_t n = 0, tn = 0;
  int differ = 0;
  std::string trusted;
  std::printf("  outage by phase:");
  for (int i = 0; i < phases; ++i) {
    OutageOptions oo;
    oo.offset_s = i * oo.period_s / phases;
    OutageResult out;
    if (i > 0 && !SmoothDriveOutages(drive, o, nullptr, oo, dr, nullptr, &out).ok()) continue;
    const OutageResult& r = i > 0 ? out : first;
    int stood, moved;
    StopsOnlyWithoutFixes(full, r, &stood, &moved);
    std::printf(" %.2f (stops +%d -%d)", r.rms_m, stood, moved);
    sum2 += r.rms_m * r.rms_m * OutageFixes(r);
    n += OutageFixes(r);
    differ += stood + moved;
    trusted += Printf(" %.2f", r.trusted_rms_m);
    if (r.trusted_fixes > 0) tsum2 += r.trusted_rms_m * r.trusted_rms_m * r.trusted_fixes;
    tn += r.trusted_fixes;
  }
  std::printf(" m; pooled %.2f m; stop flags differ on %.1f knots a phase\n", std::sqrt(sum2 / n),
              static_cast<double>(differ) / phases);
  std::printf("  outage by phase, trusted fixes (%zu of %zu):%s m; pooled %.2f m\n", tn, n,
              trusted.c_str(), std::sqrt(tsum2 / tn));
}

// The full solve's accel bias walk in o, not adapted.
void HoldFullWalk(const SmootherResult& full, SmootherOptions* o) {
  o->noise.accel_bias_walk_m_s2_rts = full.accel_bias_walk_m_s2_rts;
  o->adapt.adapt_accel_bias_walk = false;
}

// The all-else-known bound (--oracle-globals, --oracle-biases, --oracle-stops, --oracle-all): the
// outage re-solve with the full solve's global blocks held (globals), and its bias knots and GPS
// wander outside the windows (biases), and its stops (stops). Held globals come with the full
// solve's accel bias walk (the walk adaptation off; full_walk false: their own, as the default
// re-solve adapts it); the lateral adaptation runs as in the default re-solve.
SmootherOptions OracleOptions(SmootherOptions o, const SmootherResult& full, bool globals,
                              bool biases, bool stops, bool full_walk) {
  o.hold.values = full.state;
  o.hold.globals = globals;
  o.hold.biases = biases;
  if (stops)
    for (const SmootherKnot& k : full.knots) o.hold.stationary.push_back(k.stationary);
  if (globals && full_walk) HoldFullWalk(full, &o);
  return o;
}

// The outage figure under OracleOptions o at every phase; beside it the floor the fixes' own
// error sets (FloorSum2), the knots whose stop flag differs (StopsOnlyWithoutFixes) and
// what is left for the dead reckoning, sqrt(rms^2 - floor^2).
void PrintOracle(const char* label, const Drive& drive, const SmootherOptions& o,
                 const DeadReckoningTrack& dr, int phases, const SmootherResult& full) {
  double sum2 = 0, floor2 = 0;
  size_t n = 0, nf = 0;
  std::printf("  oracle %s: by phase", label);
  for (int i = 0; i < phases; ++i) {
    OutageOptions oo;
    oo.offset_s = i * oo.period_s / phases;
    OutageResult out;
    if (!SmoothDriveOutages(drive, o, nullptr, oo, dr, nullptr, &out).ok()) continue;
    size_t m = 0;
    const double f2 = FloorSum2(drive, full, out, &m);
    int stood, moved;
    StopsOnlyWithoutFixes(full, out, &stood, &moved);
    std::printf(" %.2f (floor %.2f, stops +%d -%d)", out.rms_m, std::sqrt(f2 / m), stood, moved);
    sum2 += out.rms_m * out.rms_m * OutageFixes(out);
    n += OutageFixes(out);
    floor2 += f2;
    nf += m;
  }
  const double rms = std::sqrt(sum2 / n), floor = std::sqrt(floor2 / nf);
  std::printf(" m; pooled %.2f m, floor %.2f m, dead-reckoning part %.2f m\n", rms, floor,
              std::sqrt(std::max(0.0, rms * rms - floor * floor)));
}

// A GPS antenna x_a ahead of the rear axle moves along heading + atan(omega x_a / V): in turns
// the GPS course leads the car's heading. Regressed over fixes above min_speed, the course
// minus the smoother's heading at the fix time (t - tau) on omega / V (with an intercept)
// gives x_a; a second fit adds omega itself (a heading lag, s), which a wrong time offset would
// leave. The smoother's heading is the car's, so with its antenna arm estimated this reads
// about that arm (gps_antenna_x_m); with it held at 0 (--antenna-arm 0), what the data says
// about one.
void PrintAntennaLead(const SmootherResult& r, const GpsSeries& gps, double min_speed) {
  const double tau = r.calibration.gps_time_offset_s;
  Eigen::Matrix2d a2 = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b2 = Eigen::Vector2d::Zero();
  Eigen::Matrix3d a3 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
  std::vector<double> ys, ws, om;
  for (size_t i = 0; i < gps.t_s.size(); ++i) {
    if (!(gps.speed_m_s[i] > min_speed) || !std::isfinite(gps.course_rad[i])) continue;
    const double t = gps.t_s[i] - tau;
    if (t < r.knots.front().t_s + 1 || t > r.knots.back().t_s - 1) continue;
    const double w = (HeadingAt(r, t + 0.5) - HeadingAt(r, t - 0.5)) / 1.0;
    const double v = std::max(1.0, SpeedAt(r, t));
    const double y = std::remainder(gps.course_rad[i] - HeadingAt(r, t), 2 * M_PI);
    ys.push_back(y);
    ws.push_back(w / v);
    om.push_back(w);
  }
  const size_t n = ys.size();
  if (n < 20) return;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d x(ws[i], 1.0);
    const Eigen::Vector3d x3(ws[i], om[i], 1.0);
    a2 += x * x.transpose();
    b2 += x * ys[i];
    a3 += x3 * x3.transpose();
    b3 += x3 * ys[i];
  }
  const Eigen::Vector2d s2 = a2.ldlt().solve(b2);
  const Eigen::Vector3d s3 = a3.ldlt().solve(b3);
  double r2 = 0, r3 = 0, y2 = 0, ym = 0;
  for (double y : ys) ym += y / n;
  for (size_t i = 0; i < n; ++i) {
    r2 += std::pow(ys[i] - s2.dot(Eigen::Vector2d(ws[i], 1.0)), 2);
    r3 += std::pow(ys[i] - s3.dot(Eigen::Vector3d(ws[i], om[i], 1.0)), 2);
    y2 += std::pow(ys[i] - ym, 2);
  }
  const Eigen::Matrix2d c2 = a2.inverse() * r2 / (n - 2);
  const Eigen::Matrix3d c3 = a3.inverse() * r3 / (n - 3);
  std::printf(
      "  GPS course against heading (%zu fixes): x_a %.2f +- %.2f m (RMS %.2f -> %.2f deg); "
      "with a lag term x_a %.2f +- %.2f m, lag %+.3f +- %.3f s\n",
      n, s2[0], std::sqrt(c2(0, 0)), std::sqrt(y2 / n) * 180 / M_PI, std::sqrt(r2 / n) * 180 / M_PI,
      s3[0], std::sqrt(c3(0, 0)), s3[1], std::sqrt(c3(1, 1)));
}

// The drive cut in two at its middle and each half smoothed alone: for each global parameter
// the whole drive's value, each half's, and z = (A - B) / sqrt(sigma_A^2 + sigma_B^2). Where the
// reported sigmas are honest, |z| stays under 2 about 19 times in 20; a parameter with larger
// z on a real drive is not constant over it, or its sigma is too small there.
void PrintHalves(const Drive& drive, const SmootherOptions& o, const SmootherResult& whole) {
  const double mid = 0.5 * (drive.imu.front().t_s + drive.imu.back().t_s);
  SmootherResult half[2];
  for (int h = 0; h < 2; ++h) {
    const double inf = std::numeric_limits<double>::infinity();
    const Drive d = h == 0 ? DriveWindow(drive, -inf, mid) : DriveWindow(drive, mid, inf);
    const Status st = SmoothDrive(d, o, nullptr, nullptr, &half[h]);
    if (!st.ok()) {
      std::printf("  halves: half %d: %s\n", h + 1, st.message().c_str());
      return;
    }
  }
  struct Row {
    const char* name;
    double scale;
    double (*get)(const Calibration&);
  };
  const Row rows[] = {
      {"D deg", 1, [](const Calibration& c) { return c.heading_offset_deg; }},
      {"hard x G", 1, [](const Calibration& c) { return c.hard_iron_gauss.x(); }},
      {"hard y G", 1, [](const Calibration& c) { return c.hard_iron_gauss.y(); }},
      {"s_a %", 100, [](const Calibration& c) { return c.velocity_scale; }},
      {"x_c m", 1, [](const Calibration& c) { return c.x_c_m; }},
      {"tau s", 1, [](const Calibration& c) { return c.gps_time_offset_s; }},
      {"x_a m", 1, [](const Calibration& c) { return c.gps_antenna_x_m; }},
      {"b_a m/s^2", 1, [](const Calibration& c) { return c.accel_bias_m_s2; }},
  };
  std::printf("  halves (split at %.0f s of %.0f):\n", mid - drive.imu.front().t_s,
              drive.imu.back().t_s - drive.imu.front().t_s);
  for (const Row& w : rows) {
    double v[3], sg[3];
    const SmootherResult* rs[3] = {&whole, &half[0], &half[1]};
    for (int i = 0; i < 3; ++i) {
      v[i] = w.scale * w.get(rs[i]->calibration);
      sg[i] = w.scale * w.get(rs[i]->sigma);
    }
    std::printf(
        "    %-10s whole %9.4f +- %.4f | first %9.4f +- %.4f | second %9.4f +- %.4f | z %+.1f\n",
        w.name, v[0], sg[0], v[1], sg[1], v[2], sg[2], (v[1] - v[2]) / std::hypot(sg[1], sg[2]));
  }
}

}  // namespace

// The command line: SmootherOptions' fields by flag, what to print, the recordings.
struct Args {
  SmootherOptions o;
  std::vector<std::string> paths;
  bool halves = false, oracle_globals = false, oracle_biases = false, oracle_stops = false,
       oracle_all = false, oracle_full_walk = true, windows = false;
  std::vector<std::string>
      oracle_hold;  // --oracle-hold NAME,NAME: those globals (and accel_bias_walk) held alone
  int phases = 1;
};

// 0, or the exit code with the message printed.
int ParseArgs(int argc, char** argv, Args* args) {
  SmootherOptions& o = args->o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--oracle-hold" && i + 1 < argc) {
      std::string names = argv[++i];
      for (size_t at = 0, comma; at <= names.size(); at = comma + 1) {
        comma = std::min(names.find(',', at), names.size());
        args->oracle_hold.push_back(names.substr(at, comma - at));
      }
      continue;
    }
    if (a.rfind("--", 0) == 0 && i + 1 < argc) {
      const double v = std::atof(argv[++i]);
      if (a == "--lateral")
        o.noise.lateral_noise_m_s2_rts = v;
      else if (a == "--accel")
        o.noise.accel_noise_m_s_rts = v;
      else if (a == "--accel-bias-walk")
        o.noise.accel_bias_walk_m_s2_rts = v;
      else if (a == "--gps-white")
        o.noise.gps_white_sigma_m = v;
      else if (a == "--gps-wander")
        o.noise.gps_wander_sigma_m = v;
      else if (a == "--gps-tau")
        o.noise.gps_wander_tau_s = v;
      else if (a == "--mag")
        o.noise.mag_sigma_1s_rad = v;
      else if (a == "--lat-block")
        o.adapt.lateral_adapt_block_s = v;
      else if (a == "--lat-adapt")
        o.adapt.adapt_lateral_noise = v > 0;
      else if (a == "--antenna-arm")
        o.model.estimate_antenna_arm = v != 0;
      else if (a == "--antenna-prior-sigma")
        o.priors.antenna_x_prior_sigma_m = v;
      else if (a == "--gps-velocity")
        o.model.use_gps_velocity = v != 0;
      else if (a == "--accel-arm-is-x-c")
        o.model.accel_x_arm_is_x_c = v != 0;
      else if (a == "--velocity-scale-prior")
        o.priors.velocity_scale_prior_sigma = v;
      else if (a == "--mount-yaw")
        o.model.estimate_mount_yaw = v != 0;
      else if (a == "--walk-adapt")
        o.adapt.adapt_accel_bias_walk = v != 0;
      else if (a == "--mag-adapt")
        o.adapt.adapt_mag_noise = v != 0;
      else if (a == "--halves")
        args->halves = v != 0;
      else if (a == "--altitude-suspect-sigma")
        o.gps_altitude.suspect_sigma_m = v;
      else if (a == "--altitude-check")
        o.gps_altitude.check = v != 0;
      else if (a == "--windows")
        args->windows = v != 0;
      else if (a == "--phases")
        args->phases = static_cast<int>(v);
      else if (a == "--oracle-globals")
        args->oracle_globals = v != 0;
      else if (a == "--oracle-biases")
        args->oracle_biases = v != 0;
      else if (a == "--oracle-stops")
        args->oracle_stops = v != 0;
      else if (a == "--oracle-all")
        args->oracle_all = v != 0;
      else if (a == "--oracle-full-walk")
        args->oracle_full_walk = v != 0;
      else if (a == "--mag-min-speed")
        o.noise.mag_min_speed_m_s = v;
      else if (a == "--imu-attitude")
        o.model.use_imu_attitude = v != 0;
      else if (a == "--gyro-pitch-tau")
        o.model.gyro_pitch_tau_s = v;
      else if (a == "--tilt-accel-time")
        o.model.tilt_pitch_accel_time_s = v;
      else if (a == "--walk-ratio")
        o.adapt.accel_walk_adapt_ratio = v;
      else if (a == "--rotation-factor")
        o.stops.rotation_factor = v;
      else {
        std::fprintf(stderr, "unknown option %s\n", a.c_str());
        return 2;
      }
      continue;
    }
    args->paths.push_back(a);
  }
  if (args->paths.empty()) {
    std::fprintf(stderr, "usage: smoother_real RECORDING...\n");
    return 2;
  }
  return 0;
}

namespace {

// The headline: heading RMS of the smoother beside the baseline's, the outage figure, and every
// global estimate with its sigma (beside the outage re-solve's where it moves).
void PrintHeadline(const SmootherResult& r, const BaselineResult& base, bool have_base,
                   const OutageResult& out) {
  double smoother_deg = kNaN;
  if (have_base && base.has_gps) {
    std::vector<double> t, h;
    for (const SmootherKnot& k : r.knots) {
      t.push_back(k.t_s);
      h.push_back(k.heading_rad);
    }
    smoother_deg =
        HeadingErrorAgainstCourse(t, h, base.gps, FilterOptions().min_course_speed_m_s).rms_deg;
  }
  auto he = [&](const char* key) {
    auto it = base.heading_errors.find(key);
    return it == base.heading_errors.end() ? kNaN : it->second.rms_deg;
  };
  const Calibration& c = r.calibration;
  const Calibration& s = r.sigma;
  std::printf(
      "heading RMS deg: smoother %.2f filter %.2f gyro %.2f vn100 %.2f | outage RMS %.2f+-%.2f m "
      "(max %.1f; trusted fixes %.2f) vs DR %.1f m | %s it=%d %.2fs | D %.2f+-%.2f s_a %.4f+-%.4f "
      "(outages %.4f) "
      "x_c %.2f+-%.2f "
      "tau %.3f+-%.3f x_a %.2f+-%.2f accel-x arm %.2f+-%.2f b_a %.4f+-%.4f mount yaw %.2f+-%.2f "
      "deg (outages %.2f) | accel bias walk %.4f (outages %.4f)\n",
      smoother_deg, he("filter"), he("gyro"), he("vn100_yaw"), out.rms_m, out.rms_sigma_m,
      out.max_m, out.trusted_rms_m, out.dr_rms_m, r.termination.c_str(), r.iterations, r.solve_s,
      c.heading_offset_deg, s.heading_offset_deg, c.velocity_scale, s.velocity_scale,
      out.solution.calibration.velocity_scale, c.x_c_m, s.x_c_m, c.gps_time_offset_s,
      s.gps_time_offset_s, c.gps_antenna_x_m, s.gps_antenna_x_m, r.accel_x_arm_m,
      r.accel_x_arm_sigma_m, c.accel_bias_m_s2, s.accel_bias_m_s2, r.mount_yaw_deg,
      r.mount_yaw_sigma_deg, out.solution.mount_yaw_deg, r.accel_bias_walk_m_s2_rts,
      out.solution.accel_bias_walk_m_s2_rts);
}

// The oracles args asks for (PrintOracle), in the order of the command line's description.
void PrintOracles(const Args& args, const Drive& drive, const SmootherOptions& o,
                  const SmootherResult& r, const DeadReckoningTrack& dr) {
  const int phases = args.phases;
  const bool w = args.oracle_full_walk;
  if (args.oracle_stops)
    PrintOracle("stops held", drive, OracleOptions(o, r, false, false, true, w), dr, phases, r);
  if (args.oracle_globals)
    PrintOracle("globals held", drive, OracleOptions(o, r, true, false, false, w), dr, phases, r);
  if (args.oracle_biases)
    PrintOracle("globals and biases held", drive, OracleOptions(o, r, true, true, false, w), dr,
                phases, r);
  if (!args.oracle_hold.empty()) {
    SmootherOptions held = OracleOptions(o, r, false, false, false, false);
    held.hold.global_names = args.oracle_hold;
    // "accel_bias_walk": the full solve's walk, not adapted (as with --oracle-globals).
    const std::vector<std::string>& names = args.oracle_hold;
    if (std::find(names.begin(), names.end(), "accel_bias_walk") != names.end())
      HoldFullWalk(r, &held);
    std::string label = "held:";
    for (const std::string& n : args.oracle_hold) label += " " + n;
    PrintOracle(label.c_str(), drive, held, dr, phases, r);
  }
  if (args.oracle_all)
    PrintOracle("globals, biases and stops held", drive, OracleOptions(o, r, true, true, true, w),
                dr, phases, r);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int code = ParseArgs(argc, argv, &args)) return code;
  SmootherOptions& o = args.o;
  Drive drive;
  Status st = ReadRecordings(args.paths, ReadOptions(), &drive);
  if (!st.ok()) {
    std::fprintf(stderr, "%s\n", st.message().c_str());
    return 1;
  }
  Calibration mag_cal;
  MagCalibrationResult mr;
  if (CalibrateMagnetometer(drive, CalibrationOptions(), &mr).ok()) mag_cal = mr.calibration;
  BaselineResult base;
  const bool have_base = RunBaseline(drive, mag_cal, FilterOptions(), &base).ok();
  o.marginals.compute_trajectory_sigma = false;
  // The oracles hold the full solve's values.
  o.hold.keep_values =
      args.oracle_globals || args.oracle_biases || args.oracle_all || !args.oracle_hold.empty();
  SmootherResult r;
  st = SmoothDrive(drive, o, nullptr, nullptr, &r);
  if (!st.ok()) {
    std::fprintf(stderr, "smoother: %s\n", st.message().c_str());
    return 1;
  }
  DeadReckoningTrack dr;
  if (have_base) {
    dr.t_s = base.series.t_s;
    dr.east_m = base.series.dr_east_m;
    dr.north_m = base.series.dr_north_m;
  }
  OutageResult out;
  st = SmoothDriveOutages(drive, o, nullptr, OutageOptions(), dr, nullptr, &out);
  if (args.phases > 1) PrintOutagePhases(drive, o, dr, args.phases, r, out);
  PrintHeadline(r, base, have_base, out);
  PrintOutageSplit(drive, r, out);
  if (args.windows) PrintOutageWindows(drive, r, out);
  if (have_base && base.has_gps)
    PrintAntennaLead(r, base.gps, FilterOptions().min_course_speed_m_s);
  const FieldResidualStats& fr = r.field_residual;
  std::printf(
      "  field residual: %.4f G along, %.4f G across magnetic north (B_h %.4f G; sill %.4f G, "
      "nugget %.4f G), correlated over %.0f m of road\n",
      fr.sd_along_gauss, fr.sd_across_gauss, r.horizontal_field_gauss, std::sqrt(fr.sill_gauss2),
      std::sqrt(fr.nugget_gauss2), fr.correlation_m);
  if (args.halves) PrintHalves(drive, o, r);
  PrintOracles(args, drive, o, r, dr);
  for (const std::string& n : r.notes)
    if (n.find("noise density") != std::string::npos || n.find("initial") != std::string::npos ||
        n.find("bias walk") != std::string::npos || n.find("baseline") != std::string::npos ||
        n.find("1 s sigma") != std::string::npos || n.find("levelled") != std::string::npos ||
        n.rfind("pitch:", 0) == 0 || n.rfind("GPS:", 0) == 0)
      std::printf("  note: %s\n", n.c_str());
  return 0;
}
