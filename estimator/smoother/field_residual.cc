#include "estimator/smoother/field_residual.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace navfuse {
namespace {

constexpr double kPi = 3.14159265358979323846;

double RobustSd(std::vector<double> v) {
  if (v.empty()) return kNaN;
  auto median = [](std::vector<double>& x) {
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  const double m = median(v);
  for (double& x : v) x = std::fabs(x - m);
  return 1.4826 * median(v);
}

// |a - b| wrapped to [0, pi], rad.
double TurnBetween(double a, double b) { return std::fabs(std::remainder(a - b, 2.0 * kPi)); }

// E[L^2] / E[L] of the runs of road between turns (a run ends where the heading leaves its
// start by half of turn_deg), m.
double RunLength(const std::vector<FieldResidualSample>& s, const FieldResidualOptions& o) {
  const double half_turn = 0.5 * o.turn_deg * kPi / 180.0;
  double sum = 0, sum2 = 0;
  size_t start = 0;
  for (size_t k = 1; k <= s.size(); ++k) {
    if (k < s.size() && TurnBetween(s[k].heading_rad, s[start].heading_rad) < half_turn) continue;
    const double length = s[k - 1].distance_m - s[start].distance_m;
    sum += length;
    sum2 += length * length;
    start = k;
  }
  return sum > 0 ? sum2 / sum : kNaN;
}

// The street part (field_residual.h): the semivariance of pairs across a turn less that of
// pairs on one heading, at the same lags beyond the short scale, over samples street_step_m
// apart; its standard error from the spread of that difference over street_blocks spans of road.
void MeasureStreetPart(const std::vector<FieldResidualSample>& all, const FieldResidualOptions& o,
                       FieldResidualStats* st) {
  std::vector<const FieldResidualSample*> s;
  std::vector<double> cos_h, sin_h;
  for (const FieldResidualSample& x : all)
    if (x.speed_m_s >= o.min_speed_m_s &&
        (s.empty() || x.distance_m - s.back()->distance_m >= o.street_step_m)) {
      s.push_back(&x);
      cos_h.push_back(std::cos(x.heading_rad));
      sin_h.push_back(std::sin(x.heading_rad));
    }
  if (s.size() < 2) return;
  const double straight = o.straight_tolerance_deg * kPi / 180.0;
  const double cos_turn = std::cos(o.turn_deg * kPi / 180.0);
  const double road = s.back()->distance_m - s.front()->distance_m;
  const int blocks = o.street_blocks;
  // Per block: the semivariance sums and pair counts, on one heading and turned.
  std::vector<double> same(blocks, 0.0), turned(blocks, 0.0);
  std::vector<long> n_same(blocks, 0), n_turned(blocks, 0);
  for (size_t i = 0; i < s.size(); ++i) {
    const int b = std::min(
        blocks - 1, static_cast<int>(blocks * (s[i]->distance_m - s.front()->distance_m) / road));
    for (size_t j = i + 1; j < s.size(); ++j) {
      const double d = s[j]->distance_m - s[i]->distance_m;
      if (d > o.street_max_lag_m) break;
      if (d < o.street_min_lag_m) continue;
      const double e = s[j]->across_gauss - s[i]->across_gauss;
      // One heading as the short scale's pairs are (unwrapped: not a circle later).
      if (std::fabs(s[j]->heading_rad - s[i]->heading_rad) <= straight) {
        same[b] += 0.5 * e * e;
        ++n_same[b];
      } else if (cos_h[i] * cos_h[j] + sin_h[i] * sin_h[j] <= cos_turn) {
        turned[b] += 0.5 * e * e;
        ++n_turned[b];
      }
    }
  }
  double sum_same = 0, sum_turned = 0;
  long total_same = 0, total_turned = 0;
  std::vector<double> diff;
  for (int b = 0; b < blocks; ++b) {
    sum_same += same[b], sum_turned += turned[b];
    total_same += n_same[b], total_turned += n_turned[b];
    if (n_same[b] > 0 && n_turned[b] > 0)
      diff.push_back(turned[b] / n_turned[b] - same[b] / n_same[b]);
  }
  if (total_same < o.min_street_pairs || total_turned < o.min_street_pairs) return;
  st->street_gauss2 = std::max(0.0, sum_turned / total_turned - sum_same / total_same);
  st->street_length_m = RunLength(all, o);
  if (diff.size() < 3) return;
  double mean = 0, var = 0;
  for (double x : diff) mean += x / diff.size();
  for (double x : diff) var += (x - mean) * (x - mean) / (diff.size() - 1);
  st->street_se_gauss2 = std::sqrt(var / diff.size());
}

}  // namespace

FieldResidualStats AnalyseFieldResidual(const std::vector<FieldResidualSample>& all,
                                        const FieldResidualOptions& o) {
  FieldResidualStats st;
  std::vector<FieldResidualSample> s;
  for (const FieldResidualSample& x : all)
    if (x.used && std::isfinite(x.along_gauss) && std::isfinite(x.across_gauss) &&
        std::isfinite(x.distance_m))
      s.push_back(x);
  st.samples = s.size();
  if (s.size() < 2) return st;
  st.distance_m = s.back().distance_m - s.front().distance_m;
  {
    std::vector<double> a, c;
    for (const FieldResidualSample& x : s) {
      a.push_back(x.along_gauss);
      c.push_back(x.across_gauss);
    }
    st.sd_along_gauss = RobustSd(a);
    st.sd_across_gauss = RobustSd(c);
  }
  MeasureStreetPart(s, o, &st);

  // Semivariogram of the across-field residual on straights while moving.
  const int bins = std::max(1, static_cast<int>(std::ceil(o.max_lag_m / o.bin_m)));
  std::vector<double> sum(bins, 0.0), lag_sum(bins, 0.0);
  std::vector<long> count(bins, 0);
  const double tol = o.straight_tolerance_deg * kPi / 180.0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!(s[i].speed_m_s >= o.min_speed_m_s)) continue;
    for (size_t j = i + 1; j < s.size(); ++j) {
      const double d = s[j].distance_m - s[i].distance_m;
      if (d >= o.max_lag_m) break;
      if (!(s[j].speed_m_s >= o.min_speed_m_s)) continue;
      if (std::fabs(s[j].heading_rad - s[i].heading_rad) > tol) continue;
      const int b = std::min(bins - 1, static_cast<int>(d / o.bin_m));
      const double e = s[j].across_gauss - s[i].across_gauss;
      sum[b] += 0.5 * e * e;
      lag_sum[b] += d;
      ++count[b];
    }
  }
  for (int b = 0; b < bins; ++b) {
    if (count[b] < o.min_pairs_per_bin) continue;
    st.lag_m.push_back(lag_sum[b] / count[b]);  // the pairs' mean distance
    st.semivariance_gauss2.push_back(sum[b] / count[b]);
    st.pairs.push_back(count[b]);
  }
  if (static_cast<int>(st.lag_m.size()) < o.min_bins) return st;

  // gamma(d) = nugget + sill (1 - exp(-d / l)): for each l on a log grid, nugget and sill by
  // weighted linear least squares (both kept >= 0); the l with the least squared error.
  double best = std::numeric_limits<double>::infinity();
  const int steps = 200;
  for (int q = 0; q <= steps; ++q) {
    const double l =
        o.min_length_m * std::pow(o.max_length_m / o.min_length_m, static_cast<double>(q) / steps);
    double s11 = 0, s12 = 0, s22 = 0, b1 = 0, b2 = 0;
    for (size_t k = 0; k < st.lag_m.size(); ++k) {
      const double w = static_cast<double>(st.pairs[k]);
      const double f = 1.0 - std::exp(-st.lag_m[k] / l);
      const double y = st.semivariance_gauss2[k];
      s11 += w;
      s12 += w * f;
      s22 += w * f * f;
      b1 += w * y;
      b2 += w * f * y;
    }
    const double det = s11 * s22 - s12 * s12;
    double nugget = det > 0 ? (s22 * b1 - s12 * b2) / det : 0.0;
    double sill = det > 0 ? (s11 * b2 - s12 * b1) / det : 0.0;
    if (nugget < 0) {
      nugget = 0;
      sill = s22 > 0 ? b2 / s22 : 0.0;
    }
    if (sill < 0) {
      sill = 0;
      nugget = b1 / s11;
    }
    double sse = 0;
    for (size_t k = 0; k < st.lag_m.size(); ++k) {
      const double e =
          nugget + sill * (1.0 - std::exp(-st.lag_m[k] / l)) - st.semivariance_gauss2[k];
      sse += st.pairs[k] * e * e;
    }
    if (sse < best) {
      best = sse;
      st.nugget_gauss2 = nugget;
      st.sill_gauss2 = sill;
      st.correlation_m = l;
    }
  }
  if (!(st.sill_gauss2 > 0) || st.correlation_m >= 0.999 * o.max_length_m) {
    st.correlation_m = st.sill_gauss2 = kNaN;  // no plateau within the lags
  }
  return st;
}

}  // namespace navfuse
