#include "estimator/smoother/field_residual.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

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

// The run of road each heading belongs to, counted from 0: a run ends where the heading leaves
// its start by half of turn_deg.
std::vector<int> RunIndex(const std::vector<double>& heading_rad, const FieldResidualOptions& o) {
  const double half_turn = 0.5 * o.turn_deg * kPi / 180.0;
  std::vector<int> run(heading_rad.size(), 0);
  size_t start = 0;
  for (size_t k = 1; k < heading_rad.size(); ++k) {
    run[k] = run[k - 1];
    if (TurnBetween(heading_rad[k], heading_rad[start]) < half_turn) continue;
    ++run[k];
    start = k;
  }
  return run;
}

// E[L^2] / E[L] of the runs of road between turns (RunIndex), m.
double RunLength(const std::vector<FieldResidualSample>& s, const FieldResidualOptions& o) {
  std::vector<double> heading;
  for (const FieldResidualSample& x : s) heading.push_back(x.heading_rad);
  const std::vector<int> run = RunIndex(heading, o);
  double sum = 0, sum2 = 0;
  size_t start = 0;
  for (size_t k = 1; k <= s.size(); ++k) {
    if (k < s.size() && run[k] == run[start]) continue;
    const double length = s[k - 1].distance_m - s[start].distance_m;
    sum += length;
    sum2 += length * length;
    start = k;
  }
  return sum > 0 ? sum2 / sum : kNaN;
}

// Semivariance sums and pair counts of one kind of pair, per span of road.
struct PairSums {
  explicit PairSums(int blocks) : sum(blocks, 0.0), n(blocks, 0) {}
  void Add(int block, double e) {
    sum[block] += 0.5 * e * e;
    ++n[block];
  }
  long Total() const { return std::accumulate(n.begin(), n.end(), 0L); }
  double Mean() const { return std::accumulate(sum.begin(), sum.end(), 0.0) / Total(); }
  std::vector<double> sum;
  std::vector<long> n;
};

// The street part's variance and standard error (field_residual.h) from the turned pairs
// against the pairs of one heading (`base`), the error from the spread of the spans' differences.
void SetStreetPart(const PairSums& turned, const PairSums& base, FieldResidualStats* st) {
  st->street_gauss2 = std::max(0.0, turned.Mean() - base.Mean());
  std::vector<double> diff;
  for (size_t b = 0; b < turned.n.size(); ++b)
    if (base.n[b] > 0 && turned.n[b] > 0)
      diff.push_back(turned.sum[b] / turned.n[b] - base.sum[b] / base.n[b]);
  if (diff.size() < 3) return;
  double mean = 0, var = 0;
  for (double x : diff) mean += x / diff.size();
  for (double x : diff) var += (x - mean) * (x - mean) / (diff.size() - 1);
  st->street_se_gauss2 = std::sqrt(var / diff.size());
}

// The street part (field_residual.h): the semivariance of pairs across a turn less that of
// pairs on one heading, at the same lags beyond the short scale, over samples street_step_m
// apart. Pairs on one heading are taken within one run of road (a street's own field) or on
// any run (a residue by heading, which pairs on a parallel street share), whichever differ less.
void MeasureStreetPart(const std::vector<FieldResidualSample>& all, const FieldResidualOptions& o,
                       FieldResidualStats* st) {
  std::vector<const FieldResidualSample*> s;
  std::vector<double> heading, cos_h, sin_h;
  for (const FieldResidualSample& x : all)
    if (x.speed_m_s >= o.min_speed_m_s &&
        (s.empty() || x.distance_m - s.back()->distance_m >= o.street_step_m)) {
      s.push_back(&x);
      heading.push_back(x.heading_rad);
      cos_h.push_back(std::cos(x.heading_rad));
      sin_h.push_back(std::sin(x.heading_rad));
    }
  if (s.size() < 2) return;
  const std::vector<int> run = RunIndex(heading, o);
  const double straight = o.straight_tolerance_deg * kPi / 180.0;
  const double cos_turn = std::cos(o.turn_deg * kPi / 180.0);
  const double road = s.back()->distance_m - s.front()->distance_m;
  const int blocks = o.street_blocks;
  PairSums one_heading(blocks), one_street(blocks), turned(blocks);
  for (size_t i = 0; i < s.size(); ++i) {
    const int b = std::min(
        blocks - 1, static_cast<int>(blocks * (s[i]->distance_m - s.front()->distance_m) / road));
    for (size_t j = i + 1; j < s.size(); ++j) {
      const double d = s[j]->distance_m - s[i]->distance_m;
      if (d > o.street_max_lag_m) break;
      if (d < o.street_min_lag_m) continue;
      const double e = s[j]->across_gauss - s[i]->across_gauss;
      // One heading as the short scale's pairs are (unwrapped: not a circle later).
      if (std::fabs(heading[j] - heading[i]) <= straight) {
        one_heading.Add(b, e);
        if (run[i] == run[j]) one_street.Add(b, e);
      } else if (cos_h[i] * cos_h[j] + sin_h[i] * sin_h[j] <= cos_turn) {
        turned.Add(b, e);
      }
    }
  }
  if (one_heading.Total() < o.min_street_pairs || turned.Total() < o.min_street_pairs) return;
  const bool by_street =
      one_street.Total() >= o.min_street_pairs && one_street.Mean() < one_heading.Mean();
  SetStreetPart(turned, by_street ? one_street : one_heading, st);
  st->street_length_m = RunLength(all, o);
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
