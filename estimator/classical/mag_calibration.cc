#include "estimator/classical/mag_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <thread>

#include "drivers/format.h"
#include "estimator/classical/body_frame_fit.h"
#include "estimator/common/imu_rate.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace {

// The VN-100's yaw change over samples [begin, last]: each step is the gyro's step plus the
// yaw's difference from it wrapped to +-pi, so steps of any size up to half a turn away from the
// gyro's are taken the right way round. NaN where fewer than half the steps have a yaw.
double YawSweep(const std::vector<ImuSample>& imu, const std::vector<double>& gyro_step,
                size_t begin, size_t last) {
  double sweep = 0;
  size_t with_yaw = 0;
  for (size_t k = begin; k < last; ++k) {
    const double a = imu[k].yaw_rad, b = imu[k + 1].yaw_rad;
    if (!std::isfinite(a) || !std::isfinite(b)) {
      sweep += gyro_step[k];
      continue;
    }
    sweep += gyro_step[k] + std::remainder(b - a - gyro_step[k], 2 * kPi);
    ++with_yaw;
  }
  return 2 * with_yaw >= last - begin ? sweep : kNaN;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  size_t k = static_cast<size_t>(std::clamp(p, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Body-frame b and S from the levelled 2-D fit (see the header).
void BodyCalibration(const EllipseFit& e, const Eigen::Matrix3d& r0, double mean_uz,
                     double inclination_rad, Calibration* c) {
  double b_v = e.field_gauss * std::tan(inclination_rad);
  Eigen::Vector3d b_level(e.centre_gauss.x(), e.centre_gauss.y(), mean_uz - b_v);
  Eigen::Matrix3d s_level = Eigen::Matrix3d::Identity();
  s_level.topLeftCorner<2, 2>() = e.soft_iron;
  c->hard_iron_gauss = r0.transpose() * b_level;
  c->soft_iron = r0.transpose() * s_level * r0;
}

}  // namespace

Status FindCircles(const std::vector<ImuSample>& imu, const CalibrationOptions& options,
                   CirclesSegment* segment) {
  const size_t n = imu.size();
  if (n < static_cast<size_t>(std::max(options.min_imu_samples, 3)))
    return Status::Error("too few IMU samples to look for circles (" + std::to_string(n) + ")");
  double dt_med = MeasureImuRate(imu).median_interval_s;
  if (!std::isfinite(dt_med)) return Status::Error("IMU time stamps do not increase");
  std::vector<double> w(n, 0.0);
  size_t finite = 0;
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(imu[i].gyro_rad_s.z())) {
      w[i] = imu[i].gyro_rad_s.z();
      ++finite;
    }
  }
  if (finite < n / 2) return Status::Error("the IMU has no gyro z rate to find the circles by");
  // Moving average over about smoothing_s.
  size_t half = std::max<size_t>(1, static_cast<size_t>(options.smoothing_s / dt_med / 2));
  std::vector<double> cum(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) cum[i + 1] = cum[i] + w[i];
  std::vector<int> sign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    size_t a = i >= half ? i - half : 0, b = std::min(n, i + half + 1);
    double m = (cum[b] - cum[a]) / static_cast<double>(b - a);
    if (m > options.min_turn_rate_rad_s) sign[i] = 1;
    if (m < -options.min_turn_rate_rad_s) sign[i] = -1;
  }
  const double max_step_s = std::max(options.max_sample_step_s, 2.5 * dt_med);
  auto dt_at = [&](size_t i) {
    if (i + 1 >= n) return 0.0;
    double d = imu[i + 1].t_s - imu[i].t_s;
    return (d > 0 && d < max_step_s) ? d : 0.0;
  };
  std::vector<double> gyro_step(n);
  for (size_t k = 0; k < n; ++k) gyro_step[k] = w[k] * dt_at(k);
  CirclesSegment best;
  double best_sweep = 0;
  size_t i = 0;
  while (i < n) {
    if (sign[i] == 0) {
      ++i;
      continue;
    }
    int s = sign[i];
    size_t start = i, last = i;  // last: last index with sign s
    size_t j = i + 1;
    while (j < n) {
      if (sign[j] == s) {
        last = j;
      } else if (sign[j] == -s || imu[j].t_s - imu[last].t_s > options.max_dropout_s) {
        break;
      }
      ++j;
    }
    double sweep = 0;
    for (size_t k = start; k <= last; ++k) sweep += gyro_step[k];
    if (std::abs(sweep) > best_sweep) {
      best_sweep = std::abs(sweep);
      best.begin = start;
      best.end = last + 1;
      best.t_begin_s = imu[start].t_s;
      best.t_end_s = imu[last].t_s;
      best.gyro_sweep_rad = sweep;
      best.yaw_sweep_rad = YawSweep(imu, gyro_step, start, last);
      double dur = best.t_end_s - best.t_begin_s;
      best.mean_rate_rad_s = dur > 0 ? sweep / dur : 0;
    }
    i = last + 1;
  }
  if (best_sweep < options.min_turns * 2 * kPi) {
    return Status::Error(
        Printf("no circling found: the longest sustained turn covers %.2f turns "
               "of heading; a calibration needs at least %.2f (drive 4-5 full "
               "circles)",
               best_sweep / (2 * kPi), options.min_turns));
  }
  *segment = best;
  return Status::Ok();
}

bool FitEllipse(const std::vector<Eigen::Vector2d>& points, EllipseFit* fit) {
  const size_t n = points.size();
  if (n < 6) return false;
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();
  for (const auto& p : points) mu += p;
  mu /= static_cast<double>(n);
  double ss = 0;
  for (const auto& p : points) ss += (p - mu).squaredNorm();
  double scale = std::sqrt(ss / (2.0 * n));
  if (!(scale > 0)) return false;
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(),
                  s3 = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    Eigen::Vector2d q = (p - mu) / scale;
    Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    Eigen::Vector3d d2(q.x(), q.y(), 1.0);
    s1 += d1 * d1.transpose();
    s2 += d1 * d2.transpose();
    s3 += d2 * d2.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu3(s3);
  if (!lu3.isInvertible()) return false;
  Eigen::Matrix3d t = -lu3.solve(s2.transpose());
  Eigen::Matrix3d m = s1 + s2 * t;
  Eigen::Matrix3d mc;
  mc.row(0) = m.row(2) / 2.0;
  mc.row(1) = -m.row(1);
  mc.row(2) = m.row(0) / 2.0;
  Eigen::EigenSolver<Eigen::Matrix3d> es(mc);
  if (es.info() != Eigen::Success) return false;
  int pick = -1;
  double best = 0;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d v = es.eigenvectors().col(k).real();
    double cond = 4 * v(0) * v(2) - v(1) * v(1);
    if (cond > best) {
      best = cond;
      pick = k;
    }
  }
  if (pick < 0) return false;
  Eigen::Vector3d a1 = es.eigenvectors().col(pick).real();
  Eigen::Vector3d a2 = t * a1;
  double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  Eigen::Matrix2d g;
  g << 2 * A, B, B, 2 * C;
  Eigen::Vector2d c = g.fullPivLu().solve(Eigen::Vector2d(-D, -E));
  double f0 = F + (D * c.x() + E * c.y()) / 2.0;
  if (!(std::abs(f0) > 0)) return false;
  Eigen::Matrix2d k;
  k << A, B / 2, B / 2, C;
  k /= -f0;
  k /= scale * scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ks(k);
  Eigen::Vector2d lam = ks.eigenvalues();  // ascending: lam(0) along the major axis
  if (!(lam(0) > 0) || !(lam(1) > 0) || !std::isfinite(lam(1))) return false;
  EllipseFit out;
  out.centre_gauss = mu + scale * c;
  out.semi_major_gauss = 1.0 / std::sqrt(lam(0));
  out.semi_minor_gauss = 1.0 / std::sqrt(lam(1));
  Eigen::Vector2d major = ks.eigenvectors().col(0);
  double tilt = std::atan2(major.y(), major.x());
  if (tilt > kPi / 2) tilt -= kPi;
  if (tilt <= -kPi / 2) tilt += kPi;
  out.tilt_rad = tilt;
  out.field_gauss = std::pow(lam(0) * lam(1), -0.25);
  Eigen::Vector2d sq(std::sqrt(lam(0)), std::sqrt(lam(1)));
  out.soft_iron =
      ks.eigenvectors() * sq.asDiagonal() * ks.eigenvectors().transpose() * out.field_gauss;
  // Residuals, spread and the heading sweep the points cover.
  std::vector<double> radius;
  radius.reserve(n);
  double sum2 = 0, sweep = 0, prev = kNaN;
  for (const auto& p : points) {
    Eigen::Vector2d q = out.soft_iron * (p - out.centre_gauss);
    double r = q.norm();
    radius.push_back(r);
    sum2 += (r - out.field_gauss) * (r - out.field_gauss);
    double ang = std::atan2(q.y(), q.x());
    if (std::isfinite(prev)) sweep += std::remainder(ang - prev, 2 * kPi);
    prev = ang;
  }
  out.residual_rms_gauss = std::sqrt(sum2 / n);
  out.residual_rel = out.residual_rms_gauss / out.field_gauss;
  out.radius_spread_rel = (Percentile(radius, 0.95) - Percentile(radius, 0.05)) / out.field_gauss;
  out.heading_sweep_turns = std::abs(sweep) / (2 * kPi);
  *fit = out;
  return true;
}

void FitEllipsoid(const std::vector<Eigen::Vector3d>& points, EllipsoidFit* fit) {
  *fit = EllipsoidFit();
  const size_t n = points.size();
  if (n < 10) return;
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();
  for (const auto& p : points) mu += p;
  mu /= static_cast<double>(n);
  double ss = 0;
  for (const auto& p : points) ss += (p - mu).squaredNorm();
  double scale = std::sqrt(ss / (3.0 * n));
  if (!(scale > 0)) return;
  Eigen::Matrix<double, 10, 10> nm = Eigen::Matrix<double, 10, 10>::Zero();
  for (const auto& p : points) {
    Eigen::Vector3d q = (p - mu) / scale;
    Eigen::Matrix<double, 10, 1> d;
    d << q.x() * q.x(), q.y() * q.y(), q.z() * q.z(), 2 * q.x() * q.y(), 2 * q.x() * q.z(),
        2 * q.y() * q.z(), 2 * q.x(), 2 * q.y(), 2 * q.z(), 1.0;
    nm += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> es(nm);
  if (es.info() != Eigen::Success) return;
  Eigen::Matrix<double, 10, 1> v = es.eigenvectors().col(0);
  double l0 = std::max(es.eigenvalues()(0), 1e-300), l1 = es.eigenvalues()(1);
  fit->condition = std::sqrt(std::max(l1, 0.0) / l0);
  Eigen::Matrix3d a;
  a << v(0), v(3), v(4), v(3), v(1), v(5), v(4), v(5), v(2);
  Eigen::Vector3d g(v(6), v(7), v(8));
  Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return;
  Eigen::Vector3d c = -lu.solve(g);
  double k = c.dot(a * c) - v(9);
  if (!(std::abs(k) > 0)) return;
  Eigen::Matrix3d kk = a / k / (scale * scale);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ks(kk);
  Eigen::Vector3d lam = ks.eigenvalues();
  if (!(lam(0) > 0) || !std::isfinite(lam(2))) return;
  fit->valid = true;
  fit->centre_gauss = mu + scale * c;
  fit->field_gauss = std::pow(lam(0) * lam(1) * lam(2), -1.0 / 6.0);
  Eigen::Vector3d sq = lam.cwiseSqrt();
  fit->soft_iron =
      ks.eigenvectors() * sq.asDiagonal() * ks.eigenvectors().transpose() * fit->field_gauss;
  double sum2 = 0;
  for (const auto& p : points) {
    double r = (fit->soft_iron * (p - fit->centre_gauss)).norm() - fit->field_gauss;
    sum2 += r * r;
  }
  fit->residual_rms_gauss = std::sqrt(sum2 / n);
  fit->residual_rel = fit->residual_rms_gauss / fit->field_gauss;
  // Flat circles leave a second, nearly as good quadric (the squared plane): the z parts of the
  // fit are then decided by noise.
  fit->well_conditioned = fit->condition > 3.0;
}

namespace {

// The circles' magnetometer readings with each sample's levelling rotation, and the mean
// roll/pitch over them.
Status CircleReadings(const Drive& drive, const CalibrationOptions& options,
                      MagCalibrationResult* result, std::vector<Eigen::Vector3d>* raw_out,
                      std::vector<Eigen::Matrix3d>* rot_out) {
  MagCalibrationResult& out = *result;
  std::vector<Eigen::Vector3d>& raw = *raw_out;
  std::vector<Eigen::Matrix3d>& rot = *rot_out;
  double sum_roll = 0, sum_pitch = 0;
  for (size_t i = out.circles.begin; i < out.circles.end; ++i) {
    const ImuSample& s = drive.imu[i];
    if (!s.mag_gauss.allFinite()) continue;
    double r, p;
    SampleTilt(s, out.tilt_correction, &r, &p);
    sum_roll += r;
    sum_pitch += p;
    raw.push_back(s.mag_gauss);
    rot.push_back(LevelRotation(r, p));
  }
  if (raw.size() < static_cast<size_t>(std::max(options.min_mag_readings, 6))) {
    return Status::Error("the circles (" + std::to_string(out.circles.end - out.circles.begin) +
                         " samples) have fewer than " + std::to_string(options.min_mag_readings) +
                         " magnetometer readings");
  }
  out.mean_roll_rad = sum_roll / raw.size();
  out.mean_pitch_rad = sum_pitch / raw.size();
  return Status::Ok();
}

// An error when the circles' ellipse cannot be the Earth's field seen through a usable
// calibration.
Status CheckEllipse(const EllipseFit& e, const CalibrationOptions& options) {
  if (e.field_gauss < options.min_field_gauss || e.field_gauss > options.max_field_gauss) {
    return Status::Error(
        Printf("the horizontal magnetic field on the circles is %.4g G, outside "
               "%.3g-%.3g G: not the Earth's field (wrong units?)",
               e.field_gauss, options.min_field_gauss, options.max_field_gauss));
  }
  double ratio = e.semi_minor_gauss / e.semi_major_gauss;
  if (ratio < options.min_axis_ratio) {
    return Status::Error(
        Printf("the magnetometer ellipse on the circles is too flat (short/long "
               "axis %.2f < %.2f): the data cannot support a calibration",
               ratio, options.min_axis_ratio));
  }
  if (e.heading_sweep_turns < options.min_turns) {
    return Status::Error(
        Printf("the magnetometer heading on the circles sweeps only %.2f turns; "
               "a calibration needs at least %.2f",
               e.heading_sweep_turns, options.min_turns));
  }
  return Status::Ok();
}

// The assumed magnetic inclination for b_z: the option, the dipole model at the middle GPS fix,
// or the default.
void ChooseInclination(const Drive& drive, const CalibrationOptions& options,
                       MagCalibrationResult* result) {
  MagCalibrationResult& out = *result;
  if (!drive.gps.empty()) {
    out.gps_lat_deg = drive.gps[drive.gps.size() / 2].lat_deg;
    out.gps_lon_deg = drive.gps[drive.gps.size() / 2].lon_deg;
  }
  if (std::isfinite(options.inclination_deg)) {
    out.inclination_deg = options.inclination_deg;
    out.inclination_source = "option";
  } else if (!drive.gps.empty()) {
    const GpsFix& f = drive.gps[drive.gps.size() / 2];
    out.inclination_deg = DipoleInclinationDeg(f.lat_deg, f.lon_deg);
    out.inclination_source = Printf("dipole model at lat %.4f lon %.4f", f.lat_deg, f.lon_deg);
  } else {
    out.inclination_deg = options.default_inclination_deg;
    out.inclination_source = "default (no GPS)";
  }
}

// The moving-block bootstrap's sums over the replicates.
struct BootstrapSums {
  Eigen::Vector3d sum_b = Eigen::Vector3d::Zero(), sum_b2 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_s = Eigen::Matrix3d::Zero(), sum_s2 = Eigen::Matrix3d::Zero();
  int used = 0;
};

// One bootstrap replicate: the samples drawn (each sample once, with how often it was drawn)
// and the inclination it assumes.
struct Replicate {
  std::vector<size_t> idx;
  std::vector<double> count;
  double mean_uz = 0;
  double inclination_rad = 0;
};

// The replicates, drawn in order from one generator (the same for any number of threads).
std::vector<Replicate> DrawReplicates(const CalibrationOptions& options,
                                      const MagCalibrationResult& out,
                                      const std::vector<double>& level_z) {
  const size_t n = level_z.size();
  double dur = out.circles.t_end_s - out.circles.t_begin_s;
  size_t block = std::clamp<size_t>(
      static_cast<size_t>(options.bootstrap_block_s * n / std::max(dur, 1e-6)), 1, n);
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> start_dist(0, n - block);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Replicate> reps(std::max(0, options.bootstrap_samples));
  std::vector<int> drawn(n);
  for (Replicate& r : reps) {
    std::fill(drawn.begin(), drawn.end(), 0);
    double uz = 0;
    for (size_t count = 0; count < n;) {
      size_t s0 = start_dist(rng);
      for (size_t k = s0; k < s0 + block && count < n; ++k, ++count) {
        ++drawn[k];
        uz += level_z[k];
      }
    }
    for (size_t k = 0; k < n; ++k)
      if (drawn[k] > 0) {
        r.idx.push_back(k);
        r.count.push_back(drawn[k]);
      }
    r.mean_uz = uz / n;
    r.inclination_rad = (out.inclination_deg + options.inclination_sigma_deg * normal(rng)) * kDeg;
  }
  return reps;
}

// Moving-block bootstrap: blocks of bootstrap_block_s keep the correlation along a turn. Each
// replicate refines from the full body-frame solution (when refined) or refits the ellipse; the
// replicates are fitted on bootstrap_threads threads and summed in order.
BootstrapSums Bootstrap(const CalibrationOptions& options, const MagCalibrationResult& out,
                        const std::vector<Eigen::Vector3d>& raw,
                        const std::vector<Eigen::Matrix3d>& rot,
                        const std::vector<Eigen::Vector2d>& level_xy,
                        const std::vector<double>& level_z, const Eigen::Matrix3d& r0,
                        const BodyFit& body, bool refined) {
  const std::vector<Replicate> reps = DrawReplicates(options, out, level_z);
  std::vector<std::optional<Calibration>> fits(reps.size());
  auto fit = [&](size_t i) {
    const Replicate& rep = reps[i];
    Calibration cb;
    if (refined) {
      // Started at the full solution: a few Gauss-Newton steps reach the replicate's optimum.
      BodyFit bb =
          RefineBodyFrame(body.p, raw, rot, std::tan(rep.inclination_rad), rep.idx, 4, &rep.count);
      if (!bb.p.allFinite()) return;
      cb.hard_iron_gauss = bb.p.head<3>();
      cb.soft_iron = SoftFromParams(bb.p);
    } else {
      std::vector<Eigen::Vector2d> bxy;
      for (size_t q = 0; q < rep.idx.size(); ++q)
        bxy.insert(bxy.end(), rep.count[q], level_xy[rep.idx[q]]);
      EllipseFit eb;
      if (!FitEllipse(bxy, &eb)) return;
      BodyCalibration(eb, r0, rep.mean_uz, rep.inclination_rad, &cb);
    }
    fits[i] = cb;
  };
  const int threads = std::max(1, std::min<int>(options.bootstrap_threads, reps.size()));
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w)
    pool.emplace_back([&, w]() {
      for (size_t i = w; i < reps.size(); i += threads) fit(i);
    });
  for (size_t i = 0; i < reps.size(); i += threads) fit(i);
  for (std::thread& t : pool) t.join();
  BootstrapSums sums;
  for (const std::optional<Calibration>& cb : fits) {
    if (!cb) continue;
    sums.sum_b += cb->hard_iron_gauss;
    sums.sum_b2 += cb->hard_iron_gauss.cwiseProduct(cb->hard_iron_gauss);
    sums.sum_s += cb->soft_iron;
    sums.sum_s2 += cb->soft_iron.cwiseProduct(cb->soft_iron);
    ++sums.used;
  }
  return sums;
}

// The calibration's sigmas from the bootstrap sums.
void BootstrapSigma(const BootstrapSums& sums, MagCalibrationResult* result) {
  MagCalibrationResult& out = *result;
  const Eigen::Vector3d& sum_b = sums.sum_b;
  const Eigen::Vector3d& sum_b2 = sums.sum_b2;
  const Eigen::Matrix3d& sum_s = sums.sum_s;
  const Eigen::Matrix3d& sum_s2 = sums.sum_s2;
  const int used = sums.used;
  out.bootstrap_used = used;
  out.sigma = Calibration();
  out.sigma.soft_iron.setZero();
  out.sigma.velocity_scale = 0;
  if (used >= 2) {
    Eigen::Vector3d mb = sum_b / used;
    out.sigma.hard_iron_gauss =
        ((sum_b2 / used - mb.cwiseProduct(mb)).cwiseMax(0.0) * used / (used - 1.0)).cwiseSqrt();
    Eigen::Matrix3d ms = sum_s / used;
    out.sigma.soft_iron =
        ((sum_s2 / used - ms.cwiseProduct(ms)).cwiseMax(0.0) * used / (used - 1.0)).cwiseSqrt();
  }
}

// What the calibration assumed and how far to trust it, for the report.
void CalibrationNotes(const CalibrationOptions& options, int used, MagCalibrationResult* result) {
  MagCalibrationResult& out = *result;
  const EllipseFit& e = out.ellipse;
  out.notes.push_back(
      "hard/soft iron: 2-D ellipse fit of the field levelled by the circles' "
      "mean roll/pitch (shifted to the gyro's where that was found), refined in "
      "the body frame with each sample's roll/pitch (shifted the same) "
      "(S = blockdiag(S2, 1), S2 symmetric with det 1: S_zz = 1 and no "
      "horizontal-vertical coupling)");
  out.notes.push_back(
      "the vertical coupling of the soft iron (S_xz, S_yz) is not observable from level circles: "
      "it shifts the circle by (S^-1)_hz B_z, a constant that looks like hard iron, so b_x, b_y "
      "are the effective level-ground centre, which is what heading needs. A bias of the roll/"
      "pitch used for levelling shifts it the same way, by B_z sin(bias) (" +
      Printf("%.4f", e.field_gauss * std::tan(out.inclination_deg * kDeg) * std::sin(kDeg)) +
      " G per degree here): hence the levelling by the gyro, which no accelerometer bias or "
      "sustained turn tilts");
  out.notes.push_back("b_z assumes magnetic inclination " + Printf("%.1f", out.inclination_deg) +
                      " deg (" + out.inclination_source + "); its sigma carries " +
                      Printf("%.1f", options.inclination_sigma_deg) + " deg of dip uncertainty");
  out.notes.push_back("sigma: moving-block bootstrap, " + std::to_string(used) +
                      " replicates, blocks of " + Printf("%.1f", options.bootstrap_block_s) + " s");
  if (!out.ellipsoid.well_conditioned) {
    out.notes.push_back(
        Printf("3-D ellipsoid fit is ill-conditioned (condition %.2f): the circles "
               "are nearly planar, its z parts are not usable",
               out.ellipsoid.condition));
  }
}

}  // namespace

Status CalibrateMagnetometer(const Drive& drive, const CalibrationOptions& options,
                             MagCalibrationResult* result) {
  MagCalibrationResult out;
  Status st = FindCircles(drive.imu, options, &out.circles);
  if (!st.ok()) return st;
  if (options.level_from_gyro) {
    out.tilt_correction = EstimateTiltCorrection(drive.imu);
    out.notes.push_back(out.tilt_correction.note);
  }
  std::vector<Eigen::Vector3d> raw;
  std::vector<Eigen::Matrix3d> rot;
  st = CircleReadings(drive, options, &out, &raw, &rot);
  if (!st.ok()) return st;
  const Eigen::Matrix3d r0 = LevelRotation(out.mean_roll_rad, out.mean_pitch_rad);
  std::vector<Eigen::Vector2d> level_xy(raw.size());
  std::vector<double> level_z(raw.size());
  double mean_uz = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    Eigen::Vector3d u = r0 * raw[i];
    level_xy[i] = u.head<2>();
    level_z[i] = u.z();
    mean_uz += u.z();
  }
  mean_uz /= raw.size();

  if (!FitEllipse(level_xy, &out.ellipse)) {
    return Status::Error("the magnetometer x/y readings on the circles do not form an ellipse");
  }
  const EllipseFit& e = out.ellipse;
  st = CheckEllipse(e, options);
  if (!st.ok()) return st;
  FitEllipsoid(raw, &out.ellipsoid);
  ChooseInclination(drive, options, &out);
  BodyCalibration(e, r0, mean_uz, out.inclination_deg * kDeg, &out.calibration);
  std::vector<size_t> all(raw.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  Eigen::Matrix<double, 6, 1> p0;
  p0 << out.calibration.hard_iron_gauss, out.calibration.soft_iron(0, 0),
      0.5 * (out.calibration.soft_iron(0, 1) + out.calibration.soft_iron(1, 0)), e.field_gauss;
  BodyFit body = RefineBodyFrame(p0, raw, rot, std::tan(out.inclination_deg * kDeg), all, 15);
  bool refined = body.p.allFinite() && body.p(3) > 0 && body.p(5) > 0 &&
                 (body.p.head<3>() - p0.head<3>()).norm() < 0.5 * e.field_gauss;
  if (refined) {
    out.calibration.hard_iron_gauss = body.p.head<3>();
    out.calibration.soft_iron = SoftFromParams(body.p);
    out.body_fit_rms_gauss = body.rms;
  } else {
    out.notes.push_back("body-frame refinement did not converge: levelled 2-D fit kept");
  }

  const BootstrapSums sums =
      Bootstrap(options, out, raw, rot, level_xy, level_z, r0, body, refined);
  BootstrapSigma(sums, &out);
  CalibrationNotes(options, sums.used, &out);
  *result = out;
  return Status::Ok();
}

}  // namespace navfuse