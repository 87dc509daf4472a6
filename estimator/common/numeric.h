// Small numeric helpers every estimator uses: angle constants and wrapping, runs of flags, linear
// interpolation on a sorted time axis, median and the MAD's Gaussian scale.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;  // radians per degree
// sigma of a normal distribution over its median absolute deviation.
constexpr double kMadToSigma = 1.4826;

// a wrapped into (-pi, pi].
inline double WrapAngle(double a) {
  double w = std::remainder(a, 2 * kPi);
  if (w <= -kPi) w += 2 * kPi;
  return w;
}

// Degrees wrapped into [0, 360); NaN stays NaN.
inline double Wrap360(double deg) {
  if (!std::isfinite(deg)) return deg;
  const double w = std::fmod(deg, 360.0);
  return w < 0 ? w + 360.0 : w;
}

// A run of set flags, [begin, end).
struct Run {
  size_t begin, end;
};
// The runs of set entries of flag (any type that tests as a bool), in order.
template <class Flag>
std::vector<Run> Runs(const std::vector<Flag>& flag) {
  std::vector<Run> runs;
  size_t i = 0;
  while (i < flag.size()) {
    if (!flag[i]) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < flag.size() && flag[j]) ++j;
    runs.push_back({i, j});
    i = j;
  }
  return runs;
}

// v at x, linear between the samples of the sorted axis t; NaN outside [t.front(), t.back()].
inline double InterpLinear(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty() || x < t.front() || x > t.back()) return kNaN;
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const size_t i = static_cast<size_t>(it - t.begin()) - 1;
  if (i + 1 >= t.size()) return v[i];
  const double f = (x - t[i]) / (t[i + 1] - t[i]);
  return v[i] + f * (v[i + 1] - v[i]);
}

// As InterpLinear, but held at the end values outside the axis (NaN only when t is empty).
inline double InterpClamped(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty()) return kNaN;
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const size_t i = std::upper_bound(t.begin(), t.end(), x) - t.begin() - 1;
  const double f = (x - t[i]) / (t[i + 1] - t[i]);
  return v[i] + f * (v[i + 1] - v[i]);
}

// The upper median (element n/2 in order); NaN when empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

// Robust sigma of values centred on zero: kMadToSigma times the median of |v|; NaN when empty.
inline double MadSigmaAboutZero(std::vector<double> v) {
  for (double& x : v) x = std::fabs(x);
  return kMadToSigma * Median(std::move(v));
}

}  // namespace navfuse
