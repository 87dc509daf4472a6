#include "estimator/smoother/noise_adaptation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/format.h"
#include "factors/lateral_accel_factor.h"

namespace navfuse {
namespace smoother {
namespace {

// The noise density the residuals ids (of intervals index) show at the solution: the robust
// (MAD) scale of the whitened residuals times the density they were whitened with. NaN with
// fewer than min_blocks disjoint blocks.
// The errors are correlated over seconds (slip, body roll, road), so the scale is taken of means
// over block_n consecutive intervals: a density is sigma(mean over T) * sqrt(T), which for white
// noise is the same at every T and for correlated noise grows with T. The means are of every
// block_n consecutive intervals, overlapping (as the overlapping Allan variance takes them):
// disjoint blocks alone leave a short drive a few dozen means, whose median scatters by a
// quarter, and the walk, set from its square, by half.
double MeasuredDensity(const Built& b, const std::vector<ceres::ResidualBlockId>& ids,
                       const std::vector<int>& index, double density, int block_n,
                       size_t min_blocks) {
  std::vector<double> a, run;  // run: the residuals of the current run of consecutive intervals
  a.reserve(ids.size());
  size_t disjoint = 0;
  double sum = 0;  // of run's last block_n
  auto end_run = [&] {
    disjoint += run.size() / block_n;
    run.clear();
    sum = 0;
  };
  for (size_t i = 0; i < ids.size(); ++i) {
    double r = 0, cost = 0;
    if (!b.problem->EvaluateResidualBlock(ids[i], false, &cost, &r, nullptr)) continue;
    // whitened r = e / (density / sqrt(c)): the mean of r over a block of equal c, divided by
    // sqrt(block_n), has the density's scale when the noise is white.
    if (i > 0 && index[i] != index[i - 1] + 1) end_run();
    run.push_back(r);
    sum += r;
    const size_t m = run.size();
    if (m > static_cast<size_t>(block_n)) sum -= run[m - 1 - block_n];
    if (m >= static_cast<size_t>(block_n))
      a.push_back(std::abs(sum) / std::sqrt(static_cast<double>(block_n)));
  }
  end_run();
  if (disjoint < min_blocks) return kNaN;
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return 1.4826 * a[a.size() / 2] * density;
}

// The lateral factor's error at the solution, knot by knot, against the samples' white noise
// in it (LateralIncrement::accel_y_mean_variance): the robust variance of the errors, less
// their yaw-acceleration part (x_c^2 s_w^2), over the median white variance. Slow errors (the
// speed's, body roll, camber) are in the knot's error as much as the white noise is, and the
// errors-in-variables ratio needs all of it; NaN with too few knots.
double KnotErrorOverWhite(const Prepared& p, const State& s, const std::vector<int>& knots,
                          size_t min_knots) {
  std::vector<double> e, white, eiv;
  for (int k : knots) {
    const LateralIncrement& l = p.inc.lateral[k];
    if (!(l.accel_y_mean_variance_m2_s4 > 0)) continue;
    e.push_back(std::abs(LateralAccelFactor::Error(l, s.speed[k], s.speed[k + 1],
                                                   s.gyro_bias[p.bias_index[k]], s.x_c,
                                                   s.lateral_bias, s.mount_yaw)));
    white.push_back(l.accel_y_mean_variance_m2_s4);
    eiv.push_back(s.x_c * s.x_c * l.omega_dot_variance_rad2_s4);
  }
  if (e.size() < min_knots) return kNaN;
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double sd = 1.4826 * median(e);
  return (sd * sd - median(eiv)) / median(white);
}

}  // namespace

Eigen::Vector2d KnotFieldResidual(const Prepared& p, const State& s, int k) {
  const Eigen::Vector2d h = MagnetometerFactor::Horizontal(p.mag[k], s.hard_iron.data(),
                                                           s.soft_h.data(), s.soft_v.data());
  const double mh = s.heading[k] - s.heading_offset;
  return (h - Eigen::Vector2d(std::cos(mh), -std::sin(mh))) / SoftIronScale(s);
}

namespace {

// Its size at every knot, gauss (NaN where the knot has no factor).
std::vector<double> MagResidualGauss(const Prepared& p, const State& s) {
  std::vector<double> r(p.num_knots, kNaN);
  for (int k = 0; k < p.num_knots; ++k)
    if (p.mag_ok[k]) r[k] = KnotFieldResidual(p, s, k).norm();
  return r;
}

}  // namespace

std::vector<FieldResidualSample> FieldResidualSamples(const Prepared& p, const State& s) {
  const int K = p.num_knots;
  std::vector<FieldResidualSample> field(K);
  double road = 0;
  for (int k = 0; k < K; ++k) {
    if (k > 0) road += 0.5 * (std::fabs(s.speed[k - 1]) + std::fabs(s.speed[k])) * p.dt;
    FieldResidualSample& f = field[k];
    f.distance_m = road;
    f.heading_rad = s.heading[k];
    f.speed_m_s = s.speed[k];
    f.used = p.mag_ok[k];
    if (!p.mag_measured[k]) {
      f.along_gauss = f.across_gauss = kNaN;
      continue;
    }
    // Turned from the body axes to magnetic north and east of it.
    const Eigen::Vector2d e = KnotFieldResidual(p, s, k);
    const double mh = s.heading[k] - s.heading_offset;
    f.along_gauss = e.dot(Eigen::Vector2d(std::cos(mh), -std::sin(mh)));
    f.across_gauss = e.dot(Eigen::Vector2d(std::sin(mh), std::cos(mh)));
  }
  return field;
}

double MagSigma1sFromField(const FieldResidualStats& st, double b_h_gauss,
                           const std::vector<double>& speed_m_s, double dt_s,
                           const SmootherOptions& o) {
  if (!(st.sill_gauss2 > 0) || !std::isfinite(st.correlation_m) || !(b_h_gauss > 0)) return kNaN;
  // The factor's information over the moving knots, sum dt / (sigma^2 max(1, v_ref / v)), set
  // equal to the place-fixed field's, sum v dt / (2 s^2 l): the semivariogram's own speeds.
  const double min_speed = FieldResidualOptions().min_speed_m_s;
  double weight = 0, road = 0;
  for (double v : speed_m_s) {
    const double a = std::abs(v);
    if (!(a >= min_speed)) continue;
    weight += std::min(1.0, a / o.noise.mag_reference_speed_m_s);
    road += a;
  }
  if (!(road > 0)) return kNaN;
  const double b2 = b_h_gauss * b_h_gauss;
  const double nugget = std::isfinite(st.nugget_gauss2) ? st.nugget_gauss2 / b2 : 0.0;
  // The street part holds over the runs between turns (E[L^2] / E[L] where an exponential
  // correlation holds over 2 l).
  const bool has_street = std::isfinite(st.street_gauss2) && std::isfinite(st.street_length_m);
  const double street = has_street ? st.street_gauss2 : 0.0;
  // The spread the fit and the street part leave out (the residual's variance beyond them) is
  // correlated beyond the lags, so counting it at the fitted length is a lower bound on what it
  // adds.
  double sill = st.sill_gauss2;
  if (std::isfinite(st.sd_across_gauss) && std::isfinite(st.nugget_gauss2))
    sill = std::max(sill, st.sd_across_gauss * st.sd_across_gauss - st.nugget_gauss2 - street);
  const double held_m2 =
      2.0 * sill * st.correlation_m + (has_street ? street * st.street_length_m : 0.0);
  return std::sqrt(held_m2 / b2 * weight / road + nugget * dt_s);
}

std::string RejectMagTransients(const SmootherOptions& o, const State& s, Prepared* p) {
  const std::vector<double> r = MagResidualGauss(*p, s);
  std::vector<double> finite;
  for (double v : r)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.size() < static_cast<size_t>(o.adapt.mag_transient_min_knots)) return "";
  std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
  // |r| of a 2-D normal error with sigma per axis has the median sigma sqrt(2 ln 2).
  const double sigma = finite[finite.size() / 2] / std::sqrt(2.0 * std::log(2.0));
  const double hi =
      std::max(o.adapt.mag_transient_min_gauss, o.adapt.mag_transient_reject_sigmas * sigma);
  const double lo = hi * o.adapt.mag_transient_extend_sigmas / o.adapt.mag_transient_reject_sigmas;
  const int K = p->num_knots;
  const int pad = static_cast<int>(std::lround(o.adapt.mag_transient_pad_s / p->dt));
  std::vector<char> drop(K, 0);
  int spans = 0, long_spans = 0;
  double peak = 0;
  for (int k = 0; k < K; ++k) {
    if (!(r[k] > hi)) continue;
    // Grow through the knots above `lo` (knots without a factor do not end the span).
    int a = k, e = k;
    while (a > 0 && !(r[a - 1] <= lo)) --a;
    while (e + 1 < K && !(r[e + 1] <= lo)) ++e;
    k = e;
    if ((e - a + 1) * p->dt > o.adapt.mag_transient_max_s) {
      ++long_spans;
      continue;
    }
    for (int q = std::max(0, a - pad); q <= std::min(K - 1, e + pad); ++q) drop[q] = 1;
    ++spans;
    for (int q = a; q <= e; ++q)
      if (std::isfinite(r[q])) peak = std::max(peak, r[q]);
  }
  const std::string kept = long_spans == 0
                               ? ""
                               : Printf("; %d longer than %.0f s kept (places, or the calibration)",
                                        long_spans, o.adapt.mag_transient_max_s);
  int n = 0;
  for (int k = 0; k < K; ++k) n += drop[k] && p->mag_ok[k];
  if (n == 0)
    return long_spans == 0
               ? ""
               : Printf("magnetometer: no transient field (threshold %.4f G)", hi) + kept;
  if (n > o.adapt.mag_transient_max_fraction * static_cast<double>(finite.size()))
    return Printf(
               "magnetometer: %d knots in %d spans are off the field by more than %.4f G, more "
               "than %.0f%% of the drive: kept (the calibration, not transients)",
               n, spans, hi, 100 * o.adapt.mag_transient_max_fraction) +
           kept;
  for (int k = 0; k < K; ++k)
    if (drop[k]) p->mag_ok[k] = 0;
  return Printf(
             "magnetometer: %d span%s of transient field (up to %.3f G; field residual scale "
             "%.4f G, threshold %.4f G) left out, %.1f s in all",
             spans, spans == 1 ? "" : "s", peak, sigma, hi, n * p->dt) +
         kept;
}

namespace {

bool AdaptLateralNoise(const Built& built, const SmootherOptions& o, const State& s, Prepared* pp,
                       SmootherOptions* e, std::vector<std::string>* notes) {
  Prepared& p = *pp;
  SmootherOptions& eff = *e;
  bool again = false;
  // Vehicles and mounts differ most in this residual (vibration, slip, body roll): one
  // re-weighting to the level the drive shows, within [min, max] of the option.
  const double measured = MeasuredDensity(
      built, built.lateral, built.lateral_index, eff.noise.lateral_noise_m_s2_rts,
      KnotIntervals(p, o.adapt.lateral_adapt_block_s), o.adapt.lateral_adapt_min_blocks);
  if (std::isfinite(measured)) {
    const double d =
        std::clamp(measured, o.noise.lateral_noise_m_s2_rts * o.adapt.lateral_adapt_min,
                   o.noise.lateral_noise_m_s2_rts * o.adapt.lateral_adapt_max);
    char note[160];
    std::snprintf(
        note, sizeof note,
        "lateral noise density from the residuals: %.3f m/s^2 sqrt(s) (used %.3f)", measured,
        std::abs(d / eff.noise.lateral_noise_m_s2_rts - 1.0) > o.adapt.lateral_adapt_deadband
            ? d
            : eff.noise.lateral_noise_m_s2_rts);
    notes->push_back(note);
    if (std::abs(d / eff.noise.lateral_noise_m_s2_rts - 1.0) > o.adapt.lateral_adapt_deadband) {
      again = true;
      eff.noise.lateral_noise_m_s2_rts = d;
    }
  }
  if (o.knots.yaw_accel_errors_in_variables && o.knots.yaw_accel_ratio_from_samples) {
    const double f = KnotErrorOverWhite(p, s, built.lateral_index, o.adapt.lateral_ratio_min_knots);
    if (std::isfinite(f) && f > 1.0) {
      for (LateralIncrement& l : p.inc.lateral) l.accel_y_mean_variance_m2_s4 *= f;
      notes->push_back(
          Printf("lateral: the knots' a_y error variance is %.2f x the samples' white noise "
                 "(slow errors); the errors-in-variables ratio takes it",
                 f));
      if (f > o.adapt.lateral_ratio_resolve) again = true;
    }
  }
  return again;
}

bool AdaptAccelBiasWalk(const Built& built, const SmootherOptions& o, const Prepared& p,
                        SmootherOptions* e, std::vector<std::string>* notes) {
  SmootherOptions& eff = *e;
  bool again = false;
  // The slow part of the accel error, which the bias walk should carry: one raise of the
  // walk where the residuals' means over a long block show more than the white density
  // allows for (smoother.h).
  const double ratio =
      MeasuredDensity(built, built.accel, built.accel_index, eff.noise.accel_noise_m_s_rts,
                      KnotIntervals(p, o.adapt.accel_walk_adapt_block_s),
                      o.adapt.accel_walk_adapt_min_blocks) /
      eff.noise.accel_noise_m_s_rts;
  if (std::isfinite(ratio) && ratio > o.adapt.accel_walk_adapt_ratio) {
    const double f = std::min(std::pow(ratio / o.adapt.accel_walk_adapt_ratio, 2.0),
                              o.adapt.accel_walk_adapt_max);
    notes->push_back(
        Printf("accel: residual means over %.0f s at %.2f x the white density (slow error "
               "the white density does not hold); bias walk raised from %.4f to %.4f m/s^2 sqrt(s)",
               o.adapt.accel_walk_adapt_block_s, ratio, eff.noise.accel_bias_walk_m_s2_rts,
               f * eff.noise.accel_bias_walk_m_s2_rts));
    eff.noise.accel_bias_walk_m_s2_rts *= f;
    again = true;
  }
  return again;
}

bool AdaptMagNoise(const SmootherOptions& o, const State& s, const Prepared& p, SmootherOptions* e,
                   std::vector<std::string>* notes) {
  SmootherOptions& eff = *e;
  const FieldResidualStats st = AnalyseFieldResidual(FieldResidualSamples(p, s));
  const double b_h = 1.0 / SoftIronScale(s);
  std::vector<double> speed;
  for (int k = 0; k < p.num_knots; ++k)
    if (p.mag_ok[k]) speed.push_back(s.speed[k]);
  const double measured = MagSigma1sFromField(st, b_h, speed, p.dt, o);
  if (!std::isfinite(measured)) {
    notes->push_back(
        Printf("magnetometer: the field residual reaches no sill within %.0f m of road; the "
               "1 s sigma stays %.3f rad",
               FieldResidualOptions().max_lag_m, eff.noise.mag_sigma_1s_rad));
    return false;
  }
  const double d = std::clamp(measured, o.noise.mag_sigma_1s_rad * o.adapt.mag_adapt_min,
                              o.noise.mag_sigma_1s_rad * o.adapt.mag_adapt_max);
  const bool moved = std::abs(d / eff.noise.mag_sigma_1s_rad - 1.0) > o.adapt.mag_adapt_deadband;
  // The street part with how far its variance is from none, in standard errors (where the road
  // had spans enough for one).
  std::string street;
  if (std::isfinite(st.street_gauss2)) {
    street = Printf("; a street's own %.3f of B_h over %.0f m", std::sqrt(st.street_gauss2) / b_h,
                    st.street_length_m);
    if (st.street_se_gauss2 > 0)
      street += Printf(", %.1f standard errors from none", st.street_gauss2 / st.street_se_gauss2);
  }
  notes->push_back(
      Printf("magnetometer: 1 s sigma from the field residual %.3f rad (places' field %.3f of B_h "
             "over %.0f m%s; used %.3f)",
             measured, std::sqrt(st.sill_gauss2) / b_h, st.correlation_m, street.c_str(),
             moved ? d : eff.noise.mag_sigma_1s_rad));
  if (moved) eff.noise.mag_sigma_1s_rad = d;
  return moved;
}

}  // namespace

bool RecheckMagTransients(const SmootherOptions& o, const State& s, Prepared* pp,
                          std::vector<std::string>* notes) {
  Prepared& p = *pp;
  bool again = false;
  // Solved again anyway: look for transients once more, in the smaller residuals of the
  // solution (the check before the solve had the initial values' larger ones).
  const auto mag_kept = std::count(p.mag_ok.begin(), p.mag_ok.end(), 1);
  const std::string note = RejectMagTransients(o, s, &p);
  if (!note.empty()) notes->push_back("after the first solve, " + note);
  if (std::count(p.mag_ok.begin(), p.mag_ok.end(), 1) != mag_kept) again = true;

  return again;
}

bool AdaptNoiseLevels(const Built& built, const SmootherOptions& o, const State& s, Prepared* p,
                      AdaptationState* state, SmootherOptions* eff,
                      std::vector<std::string>* notes) {
  bool again = false;
  if (!state->lateral_adapted) {
    state->lateral_adapted = true;
    again = AdaptLateralNoise(built, o, s, p, eff, notes) || again;
  }
  if (!state->walk_adapted) {
    state->walk_adapted = true;
    again = AdaptAccelBiasWalk(built, o, *p, eff, notes) || again;
  }
  if (!state->mag_adapted) {
    state->mag_adapted = true;
    again = AdaptMagNoise(o, s, *p, eff, notes) || again;
  }
  return again;
}

}  // namespace smoother
}  // namespace navfuse
