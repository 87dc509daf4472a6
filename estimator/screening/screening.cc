#include "estimator/screening/screening.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "drivers/drive_builder.h"
#include "drivers/format.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/imu_rate.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace {

void AddFlag(std::vector<DataFlag>* flags, std::string kind, double a, double b,
             std::string detail) {
  flags->push_back({std::move(kind), a, b, std::move(detail)});
}

// Event times merged into spans where neighbours are closer than join_s.
std::vector<std::pair<double, double>> Spans(const std::vector<double>& t, double join_s) {
  std::vector<std::pair<double, double>> out;
  for (double x : t) {
    if (!out.empty() && x - out.back().second <= join_s) {
      out.back().second = x;
    } else {
      out.push_back({x, x});
    }
  }
  return out;
}

// --- receive clock, from a drive log's arrival order (Drive::lines of a log are not sorted).
// Returns true when it shifted lines: then d->lines holds them, shifted (the samples must be
// rebuilt); else d->lines is left as it was.
bool RepairClock(const std::vector<LogLine>& lines, Drive* d, const ScreeningOptions& o,
                 std::vector<DataFlag>* flags) {
  if (lines.empty()) return false;
  const int64_t min_jump_ns = static_cast<int64_t>(o.clock_jump_min_s * 1e9);
  // Median IMU interval, to place the first line after a jump one interval after the last one
  // before it.
  std::vector<double> dts;
  int64_t prev = -1;
  for (const LogLine& l : lines) {
    if (l.stream != Stream::kImu) continue;
    if (prev >= 0 && l.t_ns > prev) dts.push_back((l.t_ns - prev) * 1e-9);
    prev = l.t_ns;
  }
  const double imu_dt = dts.empty() ? 0.0 : Median(dts);
  bool shifted = false;
  int64_t max_ns = lines[0].t_ns, last_imu = -1;
  int64_t last_of[2] = {-1, -1};  // per stream: the two streams may interleave a little
  int64_t offset = 0;
  std::vector<double> small_back;  // times of small steps back
  for (size_t i = 0; i < lines.size(); ++i) {
    const Stream stream = lines[i].stream;
    const int si = static_cast<int>(stream);
    int64_t t = lines[i].t_ns + offset;
    if (t < max_ns - min_jump_ns) {
      // The step: from the newest time so far to this line, one IMU interval added.
      const int64_t ref = (stream == Stream::kImu && last_imu >= 0) ? last_imu : max_ns;
      const int64_t step =
          ref - t + (stream == Stream::kImu ? static_cast<int64_t>(imu_dt * 1e9) : 0);
      const double at = ref * 1e-9;
      AddFlag(
          flags, "time_backwards", t * 1e-9, at,
          Printf("receive clock stepped back %.3f s at %.3f (the reader's notes name the line); "
                 "later lines shifted forward by that step",
                 step * 1e-9, at));
      offset += step;
      t += step;
      if (!shifted) d->lines = lines;  // copied once the first line moves
      shifted = true;
    } else if (last_of[si] > t) {
      small_back.push_back(t * 1e-9);
    }
    if (shifted) d->lines[i].t_ns = t;
    last_of[si] = std::max(last_of[si], t);
    max_ns = std::max(max_ns, t);
    if (stream == Stream::kImu) last_imu = t;
  }
  // Lines received a little out of order: the readers re-order the samples, which is harmless
  // for the estimators, but the recording deserves a word.
  for (const auto& [a, b] : Spans(small_back, 10.0)) {
    size_t n = 0;
    for (double t : small_back) n += t >= a && t <= b;
    AddFlag(
        flags, "out_of_order", a, b,
        Printf("%.0f lines received with a time earlier than the line before (by under %.1f s); "
               "samples re-ordered by time",
               static_cast<double>(n), o.clock_jump_min_s));
  }
  return shifted;
}

// Rebuilds imu/gps from lines as ReadDriveLog would; everything else kept.
void RebuildFromLines(Drive* d) {
  Drive out;
  DriveBuilder b(&out);
  for (size_t i = 0; i < d->lines.size(); ++i) {
    const LogLine& l = d->lines[i];
    b.AddLogLine(l.t_ns, l.stream, l.text, SourceRef{"screening", static_cast<int64_t>(i + 1)});
  }
  b.Finish();
  d->imu = std::move(out.imu);
  d->gps = std::move(out.gps);
  d->lines = std::move(out.lines);
}

// Motion per 1 s bin from the IMU alone.
struct Motion {
  double t0 = 0;
  std::vector<int> state;  // 1 moving, 0 still, -1 no data
  int At(double t) const {
    const double k = std::floor(t - t0);
    if (!(k >= 0) || k >= static_cast<double>(state.size())) return -1;
    return state[static_cast<size_t>(k)];
  }
  double MovingFraction(double a, double b) const {
    int moving = 0, known = 0;
    for (double t = a; t <= b; t += 1.0) {
      const int s = At(t);
      if (s < 0) continue;
      ++known;
      moving += s;
    }
    return known ? static_cast<double>(moving) / known : 0.0;
  }
};

Motion ComputeMotion(const std::vector<ImuSample>& imu, const ScreeningOptions& o) {
  Motion m;
  if (imu.empty()) return m;
  m.t0 = imu.front().t_s;
  const size_t n = static_cast<size_t>(std::floor(imu.back().t_s - m.t0)) + 1;
  std::vector<double> sg(n, 0), sg2(n, 0), sa(n, 0), sa2(n, 0), cnt(n, 0);
  for (const ImuSample& s : imu) {
    const size_t k = std::min(n - 1, static_cast<size_t>(std::floor(s.t_s - m.t0)));
    const double g = s.gyro_rad_s.z(), a = s.accel_m_s2.x();
    if (!std::isfinite(g) || !std::isfinite(a)) continue;
    sg[k] += g;
    sg2[k] += g * g;
    sa[k] += a;
    sa2[k] += a * a;
    cnt[k] += 1;
  }
  // A second's state needs kMinSamples samples: where the IMU logs fewer a second (a 1 Hz
  // driver), each second pools its neighbours, +-pool seconds (0 from 3 Hz up).
  constexpr int kMinSamples = 5;
  const double interval = MeasureImuRate(imu).median_interval_s;
  const size_t pool = std::isfinite(interval)
                          ? static_cast<size_t>(std::max(
                                0.0, std::ceil(0.5 * (kMinSamples * interval - 1.0) - 1e-9)))
                          : 0;
  m.state.assign(n, -1);
  for (size_t k = 0; k < n; ++k) {
    double c = 0, g1 = 0, g2 = 0, a1 = 0, a2 = 0;
    for (size_t j = k >= pool ? k - pool : 0; j <= std::min(n - 1, k + pool); ++j)
      c += cnt[j], g1 += sg[j], g2 += sg2[j], a1 += sa[j], a2 += sa2[j];
    if (c < kMinSamples) continue;
    const double mg = g1 / c, ma = a1 / c;
    const double vg = std::max(0.0, g2 / c - mg * mg);
    const double va = std::max(0.0, a2 / c - ma * ma);
    m.state[k] = std::fabs(mg) > o.moving_gyro_rad_s || std::sqrt(vg) > o.moving_gyro_std_rad_s ||
                 std::sqrt(va) > o.moving_accel_std_m_s2;
  }
  return m;
}

// Integral of gyro z (rad) as a function of time: the heading change the GPS-jump prediction turns
// by.
struct GyroHeading {
  std::vector<double> t, h;
  double At(double x) const {
    if (t.empty()) return 0.0;
    return InterpClamped(t, h, x);
  }
};

GyroHeading ComputeGyroHeading(const std::vector<ImuSample>& imu) {
  GyroHeading g;
  double acc = 0;
  for (size_t i = 0; i < imu.size(); ++i) {
    const double w = imu[i].gyro_rad_s.z();
    if (!std::isfinite(imu[i].t_s)) continue;
    if (!g.t.empty()) {
      const double dt = imu[i].t_s - g.t.back();
      if (dt <= 0) continue;
      // Across a gap the rate is unknown: hold the heading.
      if (dt < 1.0 && std::isfinite(w)) acc += w * dt;
    }
    g.t.push_back(imu[i].t_s);
    g.h.push_back(acc);
  }
  return g;
}

struct FixPoint {
  double t;
  Eigen::Vector2d p;
  Eigen::Vector2d v_rmc;  // NaN when the fix has no speed/course
};

// One pass of the GPS-jump gate over fixes in the given order (+1 forward, -1 backward).
std::vector<bool> JumpPass(const std::vector<FixPoint>& f, const GyroHeading& gyro,
                           const ScreeningOptions& o, bool forward) {
  const size_t n = f.size();
  std::vector<bool> bad(n, false);
  constexpr double kMaxSpeed = 70.0;  // m/s: no car moves faster
  long a1 = -1, a2 = -1;              // the two last accepted fixes, a2 the newest
  for (size_t step = 0; step < n; ++step) {
    const size_t i = forward ? step : n - 1 - step;
    const FixPoint& x = f[i];
    if (a2 < 0 || std::fabs(x.t - f[a2].t) > o.gps_jump_reset_s) {
      a1 = -1;
      a2 = static_cast<long>(i);
      continue;
    }
    const FixPoint& b = f[a2];
    const double h = std::fabs(x.t - b.t);
    Eigen::Vector2d v = Eigen::Vector2d::Constant(kNaN);
    double t_v = b.t;  // time the velocity belongs to
    if (a1 >= 0 && std::fabs(b.t - f[a1].t) > 1e-3) {
      v = (b.p - f[a1].p) / (b.t - f[a1].t);
      t_v = 0.5 * (b.t + f[a1].t);
    } else if (b.v_rmc.allFinite()) {
      v = b.v_rmc;
    }
    double err, gate = o.gps_jump_gate_m + o.gps_jump_gate_growth_m_s2 * h * h;
    if (v.allFinite()) {
      // p(t) = p_b + integral of the velocity turned by the gyro's heading change since t_v.
      Eigen::Vector2d p = b.p;
      const int steps = std::max(1, static_cast<int>(std::ceil(h / 0.2)));
      const double ds = (x.t - b.t) / steps;
      for (int k = 0; k < steps; ++k) {
        const double s = b.t + (k + 0.5) * ds;
        const double d = gyro.At(s) - gyro.At(t_v);  // clockwise positive
        const double c = std::cos(d), sn = std::sin(d);
        p += Eigen::Vector2d(v.x() * c + v.y() * sn, v.y() * c - v.x() * sn) * ds;
      }
      err = (x.p - p).norm();
    } else {
      err = (x.p - b.p).norm();
      gate += kMaxSpeed * h;
    }
    if (err > gate) {
      bad[i] = true;
      continue;
    }
    a1 = a2;
    a2 = static_cast<long>(i);
  }
  return bad;
}

// Sphere fit |m - b| = R by linear least squares; false when the data cannot tell b.
bool FitSphere(const std::vector<Eigen::Vector3d>& m, Eigen::Vector3d* b, double* r) {
  if (m.size() < 50) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : m) mean += x;
  mean /= static_cast<double>(m.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : m) cov += (x - mean) * (x - mean).transpose();
  cov /= static_cast<double>(m.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  // Heading variety puts the points on a ring: two directions of real spread needed.
  if (!(std::sqrt(std::max(0.0, es.eigenvalues()(1))) > 0.03)) return false;
  Eigen::MatrixXd a(m.size(), 4);
  Eigen::VectorXd y(m.size());
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d c = m[i] - mean;
    a.row(i) << 2 * c.x(), 2 * c.y(), 2 * c.z(), 1.0;
    y(i) = c.squaredNorm();
  }
  const Eigen::Vector4d s = a.colPivHouseholderQr().solve(y);
  const Eigen::Vector3d bc = s.head<3>();
  const double r2 = s(3) + bc.squaredNorm();
  if (!(r2 > 0) || !s.allFinite()) return false;
  *b = bc + mean;
  *r = std::sqrt(r2);
  return *r > 0.05 && *r < 3.0;
}

// The magnetometer's hard-iron centre b from a sphere fit, refitted without the points far
// off the sphere; false (b = 0) when the data cannot tell it.
bool FitMagCentre(const std::vector<ImuSample>& imu, const std::vector<size_t>& idx,
                  Eigen::Vector3d* centre) {
  std::vector<Eigen::Vector3d> sub;
  const size_t stride = std::max<size_t>(1, idx.size() / 5000);
  for (size_t k = 0; k < idx.size(); k += stride) sub.push_back(imu[idx[k]].mag_gauss);
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double r0 = 0;
  bool fitted = FitSphere(sub, &b, &r0);
  if (fitted) {
    // Once more without the points far off the sphere (the disturbances themselves).
    std::vector<double> res;
    for (const auto& x : sub) res.push_back(std::fabs((x - b).norm() - r0));
    const double cut = 3.0 * kMadToSigma * Median(res) + 0.01;
    std::vector<Eigen::Vector3d> kept;
    for (size_t k = 0; k < sub.size(); ++k)
      if (res[k] < cut) kept.push_back(sub[k]);
    Eigen::Vector3d b2;
    double r2;
    if (FitSphere(kept, &b2, &r2)) {
      b = b2;
      r0 = r2;
    }
  } else {
    b.setZero();
  }
  *centre = b;
  return fitted;
}

// Per sample the features a disturbance moves: |m - b|, and with a centre also the levelled
// vertical component and the horizontal magnitude.
std::vector<std::array<double, 3>> MagFeatures(const std::vector<ImuSample>& imu,
                                               const std::vector<size_t>& idx,
                                               const Eigen::Vector3d& b) {
  std::vector<std::array<double, 3>> feat(idx.size());
  std::vector<double> r(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) {
    const ImuSample& smp = imu[idx[k]];
    const Eigen::Vector3d c = smp.mag_gauss - b;
    double roll = 0, pitch = 0;
    SampleTilt(smp, &roll, &pitch);
    if (!std::isfinite(roll) || !std::isfinite(pitch)) roll = pitch = 0;
    const Eigen::Vector3d lv = LevelRotation(roll, pitch) * c;
    r[k] = c.norm();
    feat[k] = {r[k], lv.z(), lv.head<2>().norm()};
  }
  return feat;
}

// The running median of each of the first nf features: medians of bin_s bins, then the median
// of the bins within mag_median_window_s.
std::vector<std::array<double, 3>> RunningMedians(const std::vector<ImuSample>& imu,
                                                  const std::vector<size_t>& idx,
                                                  const std::vector<std::array<double, 3>>& feat,
                                                  int nf, double t0, double bin_s, size_t nb,
                                                  const ScreeningOptions& o) {
  std::vector<std::array<double, 3>> ref(nb);
  for (int q = 0; q < nf; ++q) {
    std::vector<std::vector<double>> bins(nb);
    for (size_t k = 0; k < idx.size(); ++k)
      bins[std::min(nb - 1, static_cast<size_t>((imu[idx[k]].t_s - t0) / bin_s))].push_back(
          feat[k][q]);
    std::vector<double> bin_med(nb, kNaN);
    for (size_t j = 0; j < nb; ++j)
      if (!bins[j].empty()) bin_med[j] = Median(bins[j]);
    const long half = static_cast<long>(0.5 * o.mag_median_window_s / bin_s);
    std::vector<double> w;
    for (long j = 0; j < static_cast<long>(nb); ++j) {
      w.clear();
      for (long u = std::max(0L, j - half); u <= std::min<long>(nb - 1, j + half); ++u)
        if (std::isfinite(bin_med[u])) w.push_back(bin_med[u]);
      ref[j][q] = Median(w);
    }
  }
  return ref;
}

void ScreenMagnetometer(Drive* d, const ScreeningOptions& o, std::vector<DataFlag>* flags) {
  std::vector<ImuSample>& imu = d->imu;
  std::vector<size_t> idx;
  for (size_t i = 0; i < imu.size(); ++i)
    if (imu[i].mag_gauss.allFinite() && std::isfinite(imu[i].t_s)) idx.push_back(i);
  if (idx.size() < 100) return;
  Eigen::Vector3d b;
  const bool fitted = FitMagCentre(imu, idx, &b);
  // Without a centre |m| follows the heading through the hard iron: be more tolerant, and use
  // |m| alone. With one, also the levelled vertical component and the horizontal magnitude:
  // a disturbance can leave |m - b| as it was, but not all three.
  const double thr = o.mag_disturbance_min_gauss * (fitted ? 1.0 : 2.0);
  const int nf = fitted ? 3 : 1;
  const double t0 = imu[idx.front()].t_s;
  const double bin_s = o.mag_bin_s;
  const size_t nb = static_cast<size_t>(std::floor((imu[idx.back()].t_s - t0) / bin_s)) + 1;
  const std::vector<std::array<double, 3>> feat = MagFeatures(imu, idx, b);
  const std::vector<std::array<double, 3>> ref =
      RunningMedians(imu, idx, feat, nf, t0, bin_s, nb, o);
  // Excursions: samples off the running median by more than the threshold.
  std::vector<double> t_off;
  std::vector<double> dev_off;
  for (size_t k = 0; k < idx.size(); ++k) {
    const double t = imu[idx[k]].t_s;
    const auto& rf = ref[std::min(nb - 1, static_cast<size_t>((t - t0) / bin_s))];
    double dev = 0;
    for (int q = 0; q < nf; ++q) {
      const double e = feat[k][q] - rf[q];
      if (std::fabs(e) > std::fabs(dev)) dev = e;
    }
    if (std::fabs(dev) > thr) {
      t_off.push_back(t);
      dev_off.push_back(dev);
    }
  }
  std::vector<std::pair<double, double>> spans;
  for (auto s : Spans(t_off, 0.5)) {
    if (s.second - s.first < o.mag_min_s) continue;
    s.first -= o.mag_pad_s;
    s.second += o.mag_pad_s;
    if (!spans.empty() && s.first <= spans.back().second) {
      spans.back().second = s.second;
    } else {
      spans.push_back(s);
    }
  }
  for (const auto& [a, e] : spans) {
    double peak = 0;
    for (size_t k = 0; k < t_off.size(); ++k)
      if (t_off[k] >= a && t_off[k] <= e && std::fabs(dev_off[k]) > std::fabs(peak))
        peak = dev_off[k];
    size_t n = 0;
    for (ImuSample& s : imu) {
      if (s.t_s < a || s.t_s > e || !s.mag_gauss.allFinite()) continue;
      s.mag_gauss.setConstant(kNaN);
      ++n;
    }
    AddFlag(flags, "mag_disturbance", a, e,
            Printf("magnetic field off its local level by up to %+.3f G (threshold %.2f G) for "
                   "%.1f s; the magnetometer readings there are left out",
                   peak, thr, e - a) +
                " (" + std::to_string(n) + " samples)");
  }
}

// Samples the readers would never leave without a time (a hand-built drive might).
void DropUntimed(Drive* drive) {
  Drive& d = *drive;
  d.imu.erase(std::remove_if(d.imu.begin(), d.imu.end(),
                             [](const ImuSample& x) { return !std::isfinite(x.t_s); }),
              d.imu.end());
  d.gps.erase(std::remove_if(d.gps.begin(), d.gps.end(),
                             [](const GpsFix& f) {
                               return !std::isfinite(f.t_s) || !std::isfinite(f.lat_deg) ||
                                      !std::isfinite(f.lon_deg);
                             }),
              d.gps.end());
}

// Step 2. IMU: repeated receive times, then gaps.
void ScreenImuTimes(Drive* drive, const ScreeningOptions& o, std::vector<DataFlag>* flags) {
  Drive& d = *drive;
  std::vector<ImuSample> kept;
  kept.reserve(d.imu.size());
  std::vector<double> dup_t;
  size_t same_data = 0;
  for (const ImuSample& s : d.imu) {
    if (!kept.empty() && s.t_s == kept.back().t_s) {
      dup_t.push_back(s.t_s);
      same_data += s.gyro_rad_s == kept.back().gyro_rad_s && s.accel_m_s2 == kept.back().accel_m_s2;
      continue;
    }
    kept.push_back(s);
  }
  for (const auto& [a, b] : Spans(dup_t, 10.0)) {
    size_t n = 0;
    for (double t : dup_t) n += t >= a && t <= b;
    AddFlag(flags, "duplicate_time", a, b,
            std::to_string(n) + " IMU samples with the receive time of the one before (" +
                std::to_string(same_data) +
                " of them identical in the whole drive); the repeats are left out");
  }
  d.imu = std::move(kept);
  std::vector<double> dts;
  for (size_t i = 1; i < d.imu.size(); ++i) dts.push_back(d.imu[i].t_s - d.imu[i - 1].t_s);
  const double med = Median(dts);
  const double gap = std::max(o.imu_gap_min_s, 10.0 * (std::isfinite(med) ? med : 0.0));
  for (size_t i = 1; i < d.imu.size(); ++i) {
    const double g = d.imu[i].t_s - d.imu[i - 1].t_s;
    if (g > gap)
      AddFlag(flags, "imu_gap", d.imu[i - 1].t_s, d.imu[i].t_s,
              Printf("no IMU sample for %.2f s (median interval %.4f s)", g, med));
  }
}

// Step 3a. Frozen GPS: runs of one position while the IMU says the car moves; the repeats are
// dropped.
void DropFrozenFixes(const Motion& motion, const ScreeningOptions& o, std::vector<GpsFix>* fixes,
                     std::vector<DataFlag>* flags) {
  std::vector<GpsFix>& gps = *fixes;
  std::vector<bool> drop(gps.size(), false);
  for (size_t i = 0; i < gps.size();) {
    size_t j = i + 1;
    while (j < gps.size() && gps[j].lat_deg == gps[i].lat_deg && gps[j].lon_deg == gps[i].lon_deg)
      ++j;
    const double a = gps[i].t_s, b = gps[j - 1].t_s;
    if (j - i >= 3 && b - a >= o.gps_frozen_min_s) {
      const double moving = motion.MovingFraction(a, b);
      std::vector<double> speeds;
      for (size_t k = i; k < j; ++k)
        if (gps[k].has_speed()) speeds.push_back(gps[k].speed_m_s);
      const double speed = Median(speeds);
      // Where the puck lets go, the next fix shows whether the car had moved meanwhile: a
      // puck pinning its position at a stop releases it a few metres on.
      double release_m = kNaN, implied = kNaN;
      if (j < gps.size()) {
        const LocalFrame fr(gps[i].lat_deg, gps[i].lon_deg, 0.0);
        release_m = fr.ToEnu(gps[j].lat_deg, gps[j].lon_deg, 0.0).head<2>().norm();
        implied = release_m / (gps[j].t_s - a);
      }
      const bool release_known = j < gps.size() && gps[j].t_s - b <= o.gps_frozen_release_max_s;
      const bool moved = moving >= o.gps_frozen_moving_fraction &&
                         (!release_known || (release_m > o.gps_frozen_release_m &&
                                             implied > o.gps_frozen_min_speed_m_s));
      if (moved || speed > o.gps_frozen_reported_speed_m_s) {
        for (size_t k = i + 1; k < j; ++k) drop[k] = true;
        AddFlag(flags, "gps_frozen", a, b,
                Printf("the same GPS position %.0f times over %.0f s while the car moved (IMU: "
                       "moving %.0f%% of the time",
                       static_cast<double>(j - i), b - a, 100.0 * moving) +
                    (std::isfinite(release_m) ? Printf("; the next fix %.0f m on", release_m)
                                              : std::string()) +
                    "); the repeats are left out");
      }
    }
    i = j;
  }
  std::vector<GpsFix> kept;
  for (size_t i = 0; i < gps.size(); ++i)
    if (!drop[i]) kept.push_back(gps[i]);
  gps = std::move(kept);
}

// Step 3b. GPS jumps: fixes that neither a forward nor a backward prediction accepts.
void DropGpsJumps(const GyroHeading& gyro, const ScreeningOptions& o, std::vector<GpsFix>* fixes,
                  std::vector<DataFlag>* flags) {
  std::vector<GpsFix>& gps = *fixes;
  if (gps.size() < 3) return;
  const LocalFrame frame(gps.front().lat_deg, gps.front().lon_deg, 0.0);
  std::vector<FixPoint> f(gps.size());
  for (size_t i = 0; i < gps.size(); ++i) {
    f[i].t = gps[i].t_s;
    f[i].p = frame.ToEnu(gps[i].lat_deg, gps[i].lon_deg, 0.0).head<2>();
    f[i].v_rmc = Eigen::Vector2d::Constant(kNaN);
    if (gps[i].has_speed() && gps[i].has_course()) {
      const double c = gps[i].course_deg * kPi / 180.0;
      f[i].v_rmc = gps[i].speed_m_s * Eigen::Vector2d(std::sin(c), std::cos(c));
    }
  }
  const std::vector<bool> fw = JumpPass(f, gyro, o, true);
  const std::vector<bool> bw = JumpPass(f, gyro, o, false);
  std::vector<double> bad_t;
  std::vector<bool> bad(gps.size());
  for (size_t i = 0; i < gps.size(); ++i) {
    bad[i] = fw[i] && bw[i];
    if (bad[i]) bad_t.push_back(gps[i].t_s);
  }
  for (const auto& [a, b] : Spans(bad_t, 3.0)) {
    // Offset: from the straight line between the good fixes on either side.
    size_t n = 0;
    double worst = 0;
    long lo = -1, hi = -1;
    for (size_t i = 0; i < gps.size(); ++i) {
      if (gps[i].t_s < a && !bad[i]) lo = static_cast<long>(i);
      if (gps[i].t_s > b && !bad[i] && hi < 0) hi = static_cast<long>(i);
    }
    for (size_t i = 0; i < gps.size(); ++i) {
      if (!bad[i] || gps[i].t_s < a || gps[i].t_s > b) continue;
      ++n;
      Eigen::Vector2d ref = lo >= 0 ? f[lo].p : f[hi].p;
      if (lo >= 0 && hi >= 0) {
        const double u = (f[i].t - f[lo].t) / (f[hi].t - f[lo].t);
        ref = f[lo].p + u * (f[hi].p - f[lo].p);
      }
      worst = std::max(worst, (f[i].p - ref).norm());
    }
    AddFlag(flags, "gps_jump", a, b,
            Printf("%.0f GPS fixes up to %.0f m off the track the neighbouring fixes and the "
                   "gyro give; left out",
                   static_cast<double>(n), worst));
  }
  std::vector<GpsFix> good;
  for (size_t i = 0; i < gps.size(); ++i)
    if (!bad[i]) good.push_back(gps[i]);
  gps = std::move(good);
}

// Step 3. GPS: dropouts flagged, frozen runs and jumps left out.
void ScreenGps(const Motion& motion, const GyroHeading& gyro, const ScreeningOptions& o,
               double t_first, double t_last, Drive* d, std::vector<DataFlag>* flags) {
  if (d->gps.empty()) {
    AddFlag(flags, "no_gps", t_first, t_last,
            "no GPS fix in the recording: the smoother and the GPS metrics need GPS; "
            "calibrate runs on the IMU alone");
    return;
  }
  std::vector<GpsFix>& gps = d->gps;
  for (size_t i = 1; i < gps.size(); ++i) {
    const double g = gps[i].t_s - gps[i - 1].t_s;
    if (g > o.gps_dropout_min_s)
      AddFlag(flags, "gps_dropout", gps[i - 1].t_s, gps[i].t_s, Printf("no GPS fix for %.1f s", g));
  }
  DropFrozenFixes(motion, o, &gps, flags);
  DropGpsJumps(gyro, o, &gps, flags);
}

// Step 5. The drive as a whole: a car that never moves, a drive without circles.
void ScreenWholeDrive(const Drive& d, const Motion& motion, const ScreeningOptions& o,
                      double t_first, double t_last, std::vector<DataFlag>* flags) {
  const double moving = motion.MovingFraction(t_first, t_last);
  double extent = 0;
  if (!d.gps.empty()) {
    const LocalFrame frame(d.gps.front().lat_deg, d.gps.front().lon_deg, 0.0);
    std::vector<double> e, nn;
    for (const GpsFix& f : d.gps) {
      const Eigen::Vector3d p = frame.ToEnu(f.lat_deg, f.lon_deg, 0.0);
      e.push_back(p.x());
      nn.push_back(p.y());
    }
    const double me = Median(e), mn = Median(nn);
    std::vector<double> dist;
    for (size_t i = 0; i < e.size(); ++i) dist.push_back(std::hypot(e[i] - me, nn[i] - mn));
    std::sort(dist.begin(), dist.end());
    extent = dist[static_cast<size_t>(0.95 * (dist.size() - 1))];
  }
  const bool never_moves = moving < o.never_moves_fraction && extent < o.never_moves_gps_extent_m;
  if (never_moves) {
    AddFlag(flags, "never_moves", t_first, t_last,
            Printf("the car never moves: the IMU says moving %.1f%% of the time", 100.0 * moving) +
                (d.gps.empty() ? std::string()
                               : Printf(", 95%% of the GPS fixes within %.1f m", extent)) +
                "; heading, iron, scale and lever arm cannot be estimated");
  }
  if (o.check_circles && !never_moves) {
    CirclesSegment seg;
    const Status st = FindCircles(d.imu, CalibrationOptions(), &seg);
    if (!st.ok()) AddFlag(flags, "no_circles", t_first, t_last, st.message());
  }
}

}  // namespace

Status ScreenDrive(const Drive& in, const ScreeningOptions& o, ScreenedDrive* out) {
  ScreenedDrive res;
  res.drive = DriveWithoutLines(in);
  Drive& d = res.drive;
  std::vector<DataFlag>& flags = res.flags;
  DropUntimed(&d);
  if (d.imu.empty()) return Status::Error("screening: the drive has no IMU samples");

  // 1. Receive clock (arrival order of a drive log's lines), then the samples again.
  if (RepairClock(in.lines, &d, o, &flags)) RebuildFromLines(&d);
  if (d.time_backwards > 0 && std::none_of(flags.begin(), flags.end(), [](const DataFlag& f) {
        return f.kind == "time_backwards" || f.kind == "out_of_order";
      })) {
    AddFlag(&flags, "out_of_order", d.imu.front().t_s, d.imu.back().t_s,
            std::to_string(d.time_backwards) +
                " samples had a receive time earlier than the one before; the reader re-ordered "
                "them (its notes say where)");
  }

  ScreenImuTimes(&d, o, &flags);
  const double t_first = d.imu.front().t_s, t_last = d.imu.back().t_s;
  const Motion motion = ComputeMotion(d.imu, o);
  const GyroHeading gyro = ComputeGyroHeading(d.imu);
  ScreenGps(motion, gyro, o, t_first, t_last, &d, &flags);
  ScreenMagnetometer(&d, o, &flags);
  ScreenWholeDrive(d, motion, o, t_first, t_last, &flags);
  std::stable_sort(flags.begin(), flags.end(),
                   [](const DataFlag& x, const DataFlag& y) { return x.t_begin_s < y.t_begin_s; });
  *out = std::move(res);
  return Status::Ok();
}

nlohmann::json FlagsToJson(const std::vector<DataFlag>& flags) {
  nlohmann::json j = nlohmann::json::array();
  for (const DataFlag& f : flags) {
    j.push_back({{"kind", f.kind},
                 {"t_begin_s", f.t_begin_s},
                 {"t_end_s", f.t_end_s},
                 {"detail", f.detail}});
  }
  return j;
}

}  // namespace navfuse