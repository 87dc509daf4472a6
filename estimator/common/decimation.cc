#include "estimator/common/decimation.h"

#include <cmath>

namespace navfuse {

std::vector<size_t> DecimatedRows(const std::vector<double>& t_s, double interval_s) {
  std::vector<size_t> rows;
  const size_t n = t_s.size();
  if (!(interval_s > 0)) {
    rows.resize(n);
    for (size_t k = 0; k < n; ++k) rows[k] = k;
    return rows;
  }
  if (n == 0) return rows;
  const double t0 = t_s.front();
  // The sample nearest to the tick of the current group, a group being the samples whose
  // nearest tick is the same.
  double tick = 0, best_distance = 0;
  size_t best = 0;
  bool open = false;
  for (size_t k = 0; k < n; ++k) {
    const double x = (t_s[k] - t0) / interval_s;
    if (!std::isfinite(x)) continue;
    const double j = std::round(x);
    const double distance = std::fabs(x - j);
    if (open && j == tick) {
      if (distance < best_distance) best = k, best_distance = distance;
      continue;
    }
    if (open) rows.push_back(best);
    tick = j, best = k, best_distance = distance, open = true;
  }
  if (open) rows.push_back(best);
  if (rows.empty() || rows.front() != 0) rows.insert(rows.begin(), 0);
  if (rows.back() != n - 1) rows.push_back(n - 1);
  return rows;
}

}  // namespace navfuse
