#include "estimator/smoother/noise_adaptation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace navfuse {
namespace smoother {
namespace {

FieldResidualStats Stats(double sill_gauss2, double length_m, double nugget_gauss2) {
  FieldResidualStats st;
  st.sill_gauss2 = sill_gauss2;
  st.correlation_m = length_m;
  st.nugget_gauss2 = nugget_gauss2;
  return st;
}

// The sigma for a long drive at 10 m/s (the default reference speed 8 m/s: 10 m/s weighs as
// itself) in a field of B_h 1 G, knots 0.1 s apart.
double SigmaAtTenMetresASecond(const FieldResidualStats& st) {
  return MagSigma1sFromField(st, 1.0, std::vector<double>(1000, 10.0), 0.1, SmootherOptions());
}

// The variance of one-second means of a field fixed to places (exponentially correlated along
// the road, sigma s, length l) driven through at speed v, times one second: the quantity the
// magnetometer's per-second sigma stands for, counted over a long drive.
// A second, slower part (sigma s_slow, length l_slow) adds to the first where given.
double MonteCarloSigma1s(double s, double l_m, double v_m_s, unsigned seed, double s_slow = 0,
                         double l_slow_m = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double step_m = 0.5, window_s = 60.0;
  const double a = std::exp(-step_m / l_m), a_slow = std::exp(-step_m / l_slow_m);
  const int per_window = static_cast<int>(window_s * v_m_s / step_m);
  double field = s * n01(rng), slow = s_slow * n01(rng), sum2 = 0;
  const int windows = 4000;
  for (int w = 0; w < windows; ++w) {
    double sum = 0;
    for (int i = 0; i < per_window; ++i) {
      sum += field + slow;
      field = a * field + s * std::sqrt(1 - a * a) * n01(rng);
      slow = a_slow * slow + s_slow * std::sqrt(1 - a_slow * a_slow) * n01(rng);
    }
    sum2 += (sum / per_window) * (sum / per_window);
  }
  return std::sqrt(sum2 / windows * window_s);
}

TEST(MagSigmaFromField, IsTheSpreadOfAPlaceFixedFieldOverOneSecondOfDriving) {
  const double s = 0.05, l = 30.0;
  const double sigma = SigmaAtTenMetresASecond(Stats(s * s, l, 0.0));
  EXPECT_NEAR(sigma, std::sqrt(2 * s * s * l / 10.0), 1e-12);
  // The mean over 60 s falls short of the long-drive limit by l / (60 v) (5%).
  EXPECT_NEAR(MonteCarloSigma1s(s, l, 10.0, 1) / sigma, 0.975, 0.04);
}

TEST(MagSigmaFromField, CountsTheSpreadBeyondTheFittedSillAsALowerBound) {
  // A field of two scales: the fit over the lags sees the short one (0.03 over 10 m); the
  // residual's spread holds the slow one too (0.03 over 150 m).
  const double s = 0.03, l = 10.0, s_slow = 0.03, l_slow = 150.0;
  FieldResidualStats st = Stats(s * s, l, 0.0);
  const double short_only = SigmaAtTenMetresASecond(st);
  st.sd_across_gauss = std::hypot(s, s_slow);
  const double both = SigmaAtTenMetresASecond(st);
  EXPECT_NEAR(both, std::sqrt(2.0) * short_only, 1e-12);
  EXPECT_LT(both, MonteCarloSigma1s(s, l, 10.0, 2, s_slow, l_slow));
  // A spread inside the fitted sill and nugget changes nothing.
  st.sd_across_gauss = 0.5 * s;
  EXPECT_EQ(SigmaAtTenMetresASecond(st), short_only);
}

// The same for a street's own field: sigma s, one value for each run of length_m.
double MonteCarloStreetSigma1s(double s, double length_m, double v_m_s, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double window_s = 60.0, window_m = window_s * v_m_s;
  double sum2 = 0;
  const int windows = 20000;
  for (int w = 0; w < windows; ++w) {
    // A window starts anywhere in a run; each run it covers adds its value times its share.
    double at = -u01(rng) * length_m, sum = 0;
    while (at < window_m) {
      const double covered = std::min(at + length_m, window_m) - std::max(at, 0.0);
      sum += s * n01(rng) * covered;
      at += length_m;
    }
    sum2 += (sum / window_m) * (sum / window_m);
  }
  return std::sqrt(sum2 / windows * window_s);
}

TEST(MagSigmaFromField, CountsAStreetsOwnFieldOverItsRuns) {
  const double s = 0.03, l = 10.0, street = 0.02, runs = 150.0;
  FieldResidualStats st = Stats(s * s, l, 0.0);
  const double short_only = SigmaAtTenMetresASecond(st);
  st.street_gauss2 = street * street;
  st.street_length_m = runs;
  const double with_street = SigmaAtTenMetresASecond(st);
  EXPECT_NEAR(with_street, std::sqrt((2 * s * s * l + street * street * runs) / 10.0), 1e-12);
  // The street part alone against driving through it: a 60 s mean falls short of the long-drive
  // limit by a third of a run over the window (8%).
  const double street_only = std::sqrt(with_street * with_street - short_only * short_only);
  EXPECT_NEAR(MonteCarloStreetSigma1s(street, runs, 10.0, 3) / street_only, 0.96, 0.04);
  // The residual's spread beyond the sill is no longer counted where the street part holds it.
  st.sd_across_gauss = std::hypot(s, street);
  EXPECT_NEAR(SigmaAtTenMetresASecond(st), with_street, 1e-12);
}

TEST(MagSigmaFromField, SlowKnotsTakeTheReferenceSpeedsSigmaAsTheFactorWidensThem) {
  const SmootherOptions o;
  // Below the reference speed the factor's variance grows as v_ref / v, which is the field's own
  // growth: the sigma is the reference speed's.
  const std::vector<double> slow(500, 4.0);
  EXPECT_NEAR(MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, slow, 0.1, o),
              std::sqrt(2 * 0.0025 * 30 / o.noise.mag_reference_speed_m_s), 1e-12);
  // Stops do not count (a stop is one place, the factor weights it as the slowest speed).
  std::vector<double> with_stops = slow;
  with_stops.insert(with_stops.end(), 500, 0.0);
  EXPECT_EQ(MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, slow, 0.1, o),
            MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, with_stops, 0.1, o));
}

TEST(MagSigmaFromField, IsInRadiansOfTheHorizontalFieldAndCountsTheNugget) {
  const SmootherOptions o;
  const std::vector<double> speed(100, 10.0);
  const double b_h = 0.2;
  EXPECT_NEAR(MagSigma1sFromField(Stats(0.0025 * b_h * b_h, 30, 0), b_h, speed, 0.1, o),
              MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, speed, 0.1, o), 1e-12);
  const double clean = MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, speed, 0.1, o);
  EXPECT_NEAR(MagSigma1sFromField(Stats(0.0025, 30, 0.01), 1.0, speed, 0.1, o),
              std::sqrt(clean * clean + 0.01 * 0.1), 1e-12);
}

TEST(MagSigmaFromField, NoSillOrNoMovingKnotIsNotMeasured) {
  const SmootherOptions o;
  EXPECT_TRUE(std::isnan(
      MagSigma1sFromField(Stats(kNaN, kNaN, 0.0), 1.0, std::vector<double>(100, 10.0), 0.1, o)));
  EXPECT_TRUE(std::isnan(
      MagSigma1sFromField(Stats(0.0025, 30, 0), 1.0, std::vector<double>(100, 0.5), 0.1, o)));
}

}  // namespace
}  // namespace smoother
}  // namespace navfuse
