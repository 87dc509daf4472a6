#include "estimator/smoother/initial_state.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace navfuse {
namespace smoother {
namespace {

// Every block sized; position and speed interpolated from the fixes (speed 0 at stops).
void InitialTrack(const Prepared& p, const SmootherOptions& o, State* s) {
  const int K = p.num_knots;
  const double dt = p.dt;
  s->heading.assign(K, 0.0);
  s->speed.assign(K, 0.0);
  s->position.assign(K, {0.0, 0.0});
  s->gyro_bias.assign(p.num_bias, 0.0);
  s->accel_bias.assign(p.num_bias, 0.0);
  const double t_end = (K - 1) * dt;
  s->wander.assign(static_cast<size_t>(std::floor(t_end / o.knots.gps_wander_knot_interval_s)) + 2,
                   {0.0, 0.0});

  std::vector<double> ft, fe, fn, fs_t, fs;
  for (const FixPoint& f : p.fixes) {
    if (f.excluded) continue;
    ft.push_back(f.t);
    fe.push_back(f.en.x());
    fn.push_back(f.en.y());
    if (std::isfinite(f.speed)) {
      fs_t.push_back(f.t);
      fs.push_back(f.speed);
    }
  }
  for (int k = 0; k < K; ++k) {
    const double t = k * dt;
    s->position[k] = {InterpClamped(ft, fe, t), InterpClamped(ft, fn, t)};
    s->speed[k] = fs.empty() ? 0.0 : InterpClamped(fs_t, fs, t);
    if (p.stationary[k]) s->speed[k] = 0.0;
  }
}

// The gyro bias from the stops and the heading it integrates to, or the baseline's where it
// has them. Returns the heading per knot, before its alignment to GPS course.
std::vector<double> InitialGyroHeading(const Prepared& p, const SmootherInitialValues* base,
                                       State* s, std::vector<std::string>* notes) {
  const int K = p.num_knots;
  const double dt = p.dt;
  // Gyro bias from the stops.
  double bsum = 0;
  int bn = 0;
  for (int k = 0; k + 1 < K; ++k)
    if (p.stationary[k] && p.stationary[k + 1] && p.inc.covered_s[k] > 0) {
      bsum += p.inc.dpsi[k] / p.inc.covered_s[k];
      ++bn;
    }
  const double bg0 = bn > 0 ? bsum / bn : 0.0;
  std::fill(s->gyro_bias.begin(), s->gyro_bias.end(), bg0);

  // Gyro heading, then the offset to GPS course, smoothed over +-30 s.
  std::vector<double> gyro(K, 0.0);
  for (int k = 0; k + 1 < K; ++k) gyro[k + 1] = gyro[k] + p.inc.dpsi[k] - bg0 * p.inc.covered_s[k];
  // The classical pipeline's values where it has them (else the above stays): its gyro bias,
  // interpolated between the stops, and its complementary-filter heading, which then gets the
  // same alignment to GPS course (the filter's own D and slow errors removed).
  if (base && base->t_s.size() > 1) {
    const SmootherInitialValues& bs = *base;
    std::vector<double> bt(bs.t_s.size());
    for (size_t i = 0; i < bt.size(); ++i) bt[i] = bs.t_s[i] - p.t0_unix;
    if (bs.gyro_bias_rad_s.size() == bt.size())
      for (int j = 0; j < p.num_bias; ++j) {
        const double b = InterpClamped(bt, bs.gyro_bias_rad_s, (j + 0.5) * p.bias_dt);
        if (std::isfinite(b)) s->gyro_bias[j] = b;
      }
    if (bs.heading_rad.size() == bt.size()) {
      // Unwrapped at the baseline's own rate before interpolating: between two samples either
      // side of +-180 deg a linear interpolation of the wrapped angle lands near 0, and the
      // knots' unwrapping then loses a whole turn (seen on a simulated drive: the solution
      // converged 360 deg off over half the drive).
      std::vector<double> unwrapped(bs.heading_rad.size());
      for (size_t i = 0; i < unwrapped.size(); ++i) {
        const double raw = bs.heading_rad[i];
        unwrapped[i] = i == 0 || !std::isfinite(unwrapped[i - 1])
                           ? raw
                           : unwrapped[i - 1] + Wrap(raw - unwrapped[i - 1]);
      }
      std::vector<double> filt(K);
      bool ok = true;
      for (int k = 0; k < K && ok; ++k) {
        filt[k] = InterpClamped(bt, unwrapped, k * dt);
        ok = std::isfinite(filt[k]);
      }
      if (ok) {
        gyro = filt;
        notes->push_back("initial values: the baseline's heading and gyro bias, aligned to GPS");
      }
    }
  }
  return gyro;
}

// The heading: gyro plus its offset to the GPS course, the median over
// +-course_offset_half_window_s.
void AlignHeadingToCourse(const Prepared& p, const SmootherOptions& o,
                          const std::vector<double>& gyro, State* s,
                          std::vector<std::string>* notes) {
  const int K = p.num_knots;
  const double dt = p.dt;
  std::vector<double> ct, cd;
  {
    std::vector<double> kt(K);
    for (int k = 0; k < K; ++k) kt[k] = k * dt;
    double prev = 0;
    bool have = false;
    for (const FixPoint& f : p.fixes) {
      if (f.excluded || !std::isfinite(f.course) || !(f.speed > o.init.course_min_speed_m_s))
        continue;
      double d = f.course - InterpClamped(kt, gyro, f.t);
      if (have) d = prev + Wrap(d - prev);
      prev = d;
      have = true;
      ct.push_back(f.t);
      cd.push_back(d);
    }
  }
  std::vector<double> smooth(cd.size());
  for (size_t i = 0, lo = 0, hi = 0; i < cd.size(); ++i) {
    while (ct[lo] < ct[i] - o.init.course_offset_half_window_s) ++lo;
    while (hi < cd.size() && ct[hi] <= ct[i] + o.init.course_offset_half_window_s) ++hi;
    std::vector<double> w(cd.begin() + lo, cd.begin() + hi);
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    smooth[i] = w[w.size() / 2];  // median: robust to course noise at low speed
  }
  for (int k = 0; k < K; ++k)
    s->heading[k] = gyro[k] + (smooth.empty() ? 0.0 : InterpClamped(ct, smooth, k * dt));
  if (smooth.empty()) notes->push_back("no GPS course: heading initialised from the gyro alone");
}

// The magnetometer calibration by linear least squares of the field against the heading (or
// the mean field where that fails, or the prior's hard iron), and b_z from the dipole dip.
void InitialMagnetometer(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                         State* s, std::vector<std::string>* notes) {
  const int K = p.num_knots;
  // Magnetometer: u(psi) = A m_h + c, A = R(-D) S_h (polar decomposition), b_h = -A^-1 c.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
  double mz = 0;
  int nm = 0;
  for (int k = 0; k < K; ++k) {
    if (!p.mag_ok[k]) continue;
    const Eigen::Vector3d& m = p.mag[k].mag_gauss;
    const Eigen::Vector3d row(m.x(), m.y(), 1.0);
    const Eigen::Vector2d u(std::cos(s->heading[k]), -std::sin(s->heading[k]));
    ata += row * row.transpose();
    atb += row * u.transpose();
    mz += m.z();
    ++nm;
  }
  bool fitted = false;
  if (nm > o.init.mag_fit_min_knots) {
    const Eigen::Matrix<double, 3, 2> x = ata.ldlt().solve(atb);
    Eigen::Matrix2d a;
    a << x(0, 0), x(1, 0), x(0, 1), x(1, 1);
    const Eigen::Vector2d c(x(2, 0), x(2, 1));
    Eigen::JacobiSVD<Eigen::Matrix2d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix2d r = svd.matrixU() * svd.matrixV().transpose();
    if (a.determinant() > 0 &&
        svd.singularValues()(1) > o.init.mag_fit_min_axis_ratio * svd.singularValues()(0)) {
      const Eigen::Matrix2d sym =
          svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
      const Eigen::Vector2d b = -a.inverse() * c;
      s->hard_iron = {b.x(), b.y(), 0.0};
      s->soft_h = {sym(0, 0), sym(0, 1), sym(1, 1)};
      s->heading_offset = std::atan2(-r(1, 0), r(0, 0));
      fitted = true;
    }
  }
  if (!fitted) {
    notes->push_back("magnetometer initial fit failed; started from the mean field");
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (int k = 0; k < K; ++k)
      if (p.mag_ok[k]) {
        mean += p.mag[k].mag_gauss;
        ++n;
      }
    if (n > 0) mean /= n;
    double rad = 0;
    for (int k = 0; k < K; ++k)
      if (p.mag_ok[k]) rad += (p.mag[k].mag_gauss - mean).head<2>().norm();
    rad = n > 0 && rad > 0 ? rad / n : o.init.mag_fallback_radius_gauss;
    s->hard_iron = {mean.x(), mean.y(), 0.0};
    s->soft_h = {1.0 / rad, 0.0, 1.0 / rad};
  }
  if (prior) {
    // The circles run's iron, in the smoother's gauge: keep its shape, fit only the scale.
    s->hard_iron = {prior->calibration.hard_iron_gauss.x(), prior->calibration.hard_iron_gauss.y(),
                    prior->calibration.hard_iron_gauss.z()};
  }
  const double scale =
      std::sqrt(std::max(1e-9, s->soft_h[0] * s->soft_h[2] - s->soft_h[1] * s->soft_h[1]));
  s->soft_v = {0.0, 0.0, scale};
  // Vertical: the corrected field's z is tan(dip) in the B_h = 1 gauge.
  const double cz =
      std::tan(p.inclination_deg * kDeg) * std::cos(p.mean_pitch) * std::cos(p.mean_roll);
  if (!prior && nm > 0) s->hard_iron[2] = mz / nm - cz / scale;
}

}  // namespace

void InitialState(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                  const SmootherInitialValues* base, State* s, std::vector<std::string>* notes) {
  InitialTrack(p, o, s);
  const std::vector<double> gyro = InitialGyroHeading(p, base, s, notes);
  AlignHeadingToCourse(p, o, gyro, s, notes);
  InitialMagnetometer(p, o, prior, s, notes);
  s->x_c = o.priors.x_c_prior_m;
  if (base && std::isfinite(base->x_c_m) &&
      std::abs(base->x_c_m - o.priors.x_c_prior_m) <
          o.init.x_c_within_prior_sigmas * o.priors.x_c_prior_sigma_m)
    s->x_c = base->x_c_m;
  s->accel_x_arm = s->x_c;
  s->velocity_scale = 1.0;
  s->time_offset = 0.0;
  s->lateral_bias = 0.0;
  s->mount_yaw = 0.0;
}

}  // namespace smoother
}  // namespace navfuse
