#include "estimator/classical/series.h"

#include <algorithm>
#include <cmath>

#include "estimator/common/numeric.h"

namespace navfuse {

std::vector<double> MovingAverage(const std::vector<double>& x, size_t half) {
  const size_t n = x.size();
  std::vector<double> cum(n + 1, 0.0), cnt(n + 1, 0.0), out(n, kNaN);
  for (size_t i = 0; i < n; ++i) {
    bool ok = std::isfinite(x[i]);
    cum[i + 1] = cum[i] + (ok ? x[i] : 0.0);
    cnt[i + 1] = cnt[i] + (ok ? 1.0 : 0.0);
  }
  for (size_t i = 0; i < n; ++i) {
    size_t a = i >= half ? i - half : 0, b = std::min(n, i + half + 1);
    double c = cnt[b] - cnt[a];
    if (c > 0) out[i] = (cum[b] - cum[a]) / c;
  }
  return out;
}

std::vector<double> MovingStd(const std::vector<double>& x, size_t half) {
  std::vector<double> sq(x.size());
  for (size_t i = 0; i < x.size(); ++i) sq[i] = x[i] * x[i];
  std::vector<double> m = MovingAverage(x, half), m2 = MovingAverage(sq, half);
  for (size_t i = 0; i < x.size(); ++i) m[i] = std::sqrt(std::max(0.0, m2[i] - m[i] * m[i]));
  return m;
}

size_t Bracket(const std::vector<double>& t_s, double t) {
  auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  if (it == t_s.begin()) return 0;
  return static_cast<size_t>(it - t_s.begin()) - 1;
}

double InterpAngle(const std::vector<double>& t_s, const std::vector<double>& a, double t) {
  if (t_s.empty() || t < t_s.front() || t > t_s.back()) return kNaN;
  size_t i = Bracket(t_s, t);
  if (i + 1 >= t_s.size()) return a[i];
  double f = (t - t_s[i]) / (t_s[i + 1] - t_s[i]);
  if (!std::isfinite(a[i]) || !std::isfinite(a[i + 1])) return kNaN;
  return WrapAngle(a[i] + f * WrapAngle(a[i + 1] - a[i]));
}

double CircularMean(const std::vector<double>& a) {
  double s = 0, c = 0;
  for (double x : a) {
    if (!std::isfinite(x)) continue;
    s += std::sin(x);
    c += std::cos(x);
  }
  if (s == 0 && c == 0) return kNaN;
  return std::atan2(s, c);
}

std::vector<double> StopInterpolated(const std::vector<double>& t, const std::vector<double>& x,
                                     const std::vector<Run>& stops) {
  std::vector<double> tm, xm;
  for (const Run& r : stops) {
    // Leave the edges out: the car is still settling.
    size_t trim = (r.end - r.begin) / 5;
    double sum = 0;
    size_t cnt = 0;
    for (size_t k = r.begin + trim; k < r.end - trim; ++k) {
      if (std::isfinite(x[k])) {
        sum += x[k];
        ++cnt;
      }
    }
    if (cnt == 0) continue;
    tm.push_back(0.5 * (t[r.begin] + t[r.end - 1]));
    xm.push_back(sum / cnt);
  }
  std::vector<double> out(t.size(), 0.0);
  if (tm.empty()) return out;
  for (size_t k = 0; k < t.size(); ++k) out[k] = InterpClamped(tm, xm, t[k]);
  return out;
}

}  // namespace navfuse
