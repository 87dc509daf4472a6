#include "estimator/common/decimation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace navfuse {
namespace {

// n samples from t0 every dt_s.
std::vector<double> Axis(double t0, double dt_s, size_t n) {
  std::vector<double> t(n);
  for (size_t k = 0; k < n; ++k) t[k] = t0 + k * dt_s;
  return t;
}

TEST(DecimatedRowsTest, EveryRowWithoutAnInterval) {
  const std::vector<double> t = Axis(1711303183.0, 0.025, 9);
  for (double interval : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_EQ(DecimatedRows(t, interval), (std::vector<size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(DecimatedRows({}, 0.2).empty());
  EXPECT_EQ(DecimatedRows({5.0}, 0.2), (std::vector<size_t>{0}));
}

TEST(DecimatedRowsTest, FortyHertzAtFiveHertzIsEveryEighthWithTheLastKept) {
  // 10 s at 40 Hz on Unix time, where a double resolves 0.24 us.
  const std::vector<double> t = Axis(1711303183.227, 0.025, 400);
  const std::vector<size_t> rows = DecimatedRows(t, 0.2);
  ASSERT_EQ(rows.size(), 51u);
  for (size_t i = 0; i + 1 < 50; ++i) EXPECT_EQ(rows[i], 8 * i) << i;
  EXPECT_EQ(rows.front(), 0u);
  EXPECT_EQ(rows.back(), 399u);  // nearest to the tick at 10 s, and the last sample
}

TEST(DecimatedRowsTest, TheSampleNearestEachTickOnAJitteredAxis) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  std::vector<double> t = Axis(100.0, 0.025, 4000);
  for (size_t k = 1; k < t.size(); ++k) t[k] += jitter(rng);
  const std::vector<size_t> rows = DecimatedRows(t, 0.2);
  for (size_t i = 0; i + 1 < rows.size(); ++i) {
    ASSERT_LT(rows[i], rows[i + 1]);
    const double tick = 100.0 + 0.2 * std::round((t[rows[i]] - 100.0) / 0.2);
    // No sample lies nearer to this row's tick.
    for (size_t k = 0; k < t.size(); ++k)
      ASSERT_GE(std::fabs(t[k] - tick), std::fabs(t[rows[i]] - tick)) << i << " " << k;
  }
  EXPECT_EQ(rows.back(), t.size() - 1);
  EXPECT_NEAR(rows.size(), 100 * 5, 2);  // 100 s at 5 Hz
}

TEST(DecimatedRowsTest, AGapHasNoRowsAndIsNotFilled) {
  std::vector<double> t = Axis(0.0, 0.025, 80);           // 0 to 1.975 s
  for (double x : Axis(12.0, 0.025, 80)) t.push_back(x);  // a 10 s gap, then 2 s more
  const std::vector<size_t> rows = DecimatedRows(t, 0.2);
  size_t before = 0, after = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i) {
      ASSERT_LT(rows[i - 1], rows[i]);
    }
    (t[rows[i]] < 5 ? before : after)++;
  }
  EXPECT_EQ(before, 11u);  // ticks 0, 0.2 .. 1.8, and 2.0 nearest to the 1.975 s sample
  EXPECT_EQ(after, 11u);
  EXPECT_NE(std::find(rows.begin(), rows.end(), 80u), rows.end());  // the gap's far side
  EXPECT_EQ(rows.back(), t.size() - 1);
}

}  // namespace
}  // namespace navfuse
