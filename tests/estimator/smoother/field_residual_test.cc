#include "estimator/smoother/field_residual.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace navfuse {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A town drive at 10 m/s, 5 samples a second: straights of `block_m` joined by 90-degree
// turns over 10 m, all to the right (round a block), or on a grid two to the right and two to
// the left (a zigzag, whose every other street is parallel). The across-field residual is an
// exponentially correlated field of length length_m and sigma sigma_gauss along the road, plus
// white noise, plus a calibration residue which depends on the heading alone (it must not show
// in the semivariogram), plus a street's own field of sigma street_gauss, one value for each
// straight and its turn.
std::vector<FieldResidualSample> TownDrive(double length_m, double sigma_gauss, double white_gauss,
                                           double residue_gauss, unsigned seed,
                                           double road_m = 8000, double block_m = 160,
                                           double street_gauss = 0, bool staircase = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double step = 2.0;  // m between samples
  const double a = std::exp(-step / length_m);
  double across = sigma_gauss * n01(rng), along = sigma_gauss * n01(rng);
  std::vector<FieldResidualSample> out;
  double heading = 0, street = street_gauss * n01(rng);
  for (double s = 0; s < road_m; s += step) {
    const double in_block = std::fmod(s, block_m + 10.0);
    const bool left = staircase && static_cast<long>(s / (block_m + 10.0)) / 2 % 2 == 1;
    if (in_block > block_m) heading += (left ? -0.5 : 0.5) * kPi * step / 10.0;  // the turn
    if (in_block < step) street = street_gauss * n01(rng);  // the next straight
    FieldResidualSample x;
    x.distance_m = s;
    x.heading_rad = heading;
    x.speed_m_s = 10.0;
    x.across_gauss = across + white_gauss * n01(rng) + residue_gauss * std::cos(heading) + street;
    x.along_gauss = along + white_gauss * n01(rng) + residue_gauss * std::sin(heading);
    out.push_back(x);
    across = a * across + sigma_gauss * std::sqrt(1 - a * a) * n01(rng);
    along = a * along + sigma_gauss * std::sqrt(1 - a * a) * n01(rng);
  }
  return out;
}

TEST(FieldResidual, RecoversTheFieldsCorrelationLengthAndSillOnStraights) {
  for (double length : {10.0, 25.0}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      const FieldResidualStats st =
          AnalyseFieldResidual(TownDrive(length, 0.01, 0.002, 0.02, seed));
      SCOPED_TRACE(testing::Message() << "length " << length << " seed " << seed);
      // Over 20 seeds the length came out within -30%/+90% of the truth (one of 20 with none),
      // the sill within 10%; the nugget trades with the length (0-0.005 G for 0.002).
      EXPECT_GT(st.correlation_m, 0.5 * length);
      EXPECT_LT(st.correlation_m, 2.0 * length);
      EXPECT_NEAR(std::sqrt(st.sill_gauss2), 0.01, 0.0015);
      EXPECT_LT(std::sqrt(st.nugget_gauss2), 0.005);
      ASSERT_FALSE(st.lag_m.empty());
      EXPECT_EQ(st.lag_m.size(), st.semivariance_gauss2.size());
      // The heading-dependent residue (0.02 G) shows in the spread but not in the fit.
      EXPECT_GT(st.sd_across_gauss, 0.012);
    }
  }
}

TEST(FieldResidual, AStreetsOwnFieldShowsAcrossTurnsAndHoldsOverTheStraight) {
  for (unsigned seed : {11u, 12u, 13u}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    // Over 30 000 m of road: 176 straights of 160 m, each with its own 0.01 G.
    const FieldResidualStats st =
        AnalyseFieldResidual(TownDrive(15, 0.01, 0.002, 0, seed, 30000, 160, 0.01));
    // Over seeds 11-21: 0.0090-0.0100.
    EXPECT_NEAR(std::sqrt(st.street_gauss2), 0.01, 0.0015);
    // Runs of a straight's 160 m and half a turn.
    EXPECT_NEAR(st.street_length_m, 165.0, 5.0);
    // The short scale is still the places' field.
    EXPECT_NEAR(std::sqrt(st.sill_gauss2), 0.01, 0.0015);
    // Without the streets' own, what the turned pairs add is the pairs' noise (seeds 11-21:
    // 0-0.0030).
    const FieldResidualStats none =
        AnalyseFieldResidual(TownDrive(15, 0.01, 0.002, 0, seed, 30000));
    EXPECT_LT(std::sqrt(none.street_gauss2), 0.004);
  }
  // Too little road for pairs of both kinds: not measured.
  EXPECT_TRUE(
      std::isnan(AnalyseFieldResidual(TownDrive(15, 0.01, 0.002, 0, 14, 300)).street_gauss2));
}

TEST(FieldResidual, AStreetsOwnFieldShowsWhereAParallelStreetSharesItsHeading) {
  for (unsigned seed : {11u, 12u, 13u}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    // A zigzag on a grid: every other straight is parallel to the one before it, 340 m on,
    // inside the lags. Pairs on one heading but on two streets differ by the streets' own
    // field as much as pairs across a turn; the pairs within one street do not.
    const FieldResidualStats st =
        AnalyseFieldResidual(TownDrive(15, 0.01, 0.002, 0, seed, 30000, 160, 0.01, true));
    // Over seeds 11-21: 0.0087-0.0112 (with every run's pairs on one heading: 0-0.007).
    EXPECT_NEAR(std::sqrt(st.street_gauss2), 0.01, 0.0015);
    // Without the streets' own field: the pairs' noise (seeds 11-21: 0-0.0029).
    const FieldResidualStats none =
        AnalyseFieldResidual(TownDrive(15, 0.01, 0.002, 0, seed, 30000, 160, 0, true));
    EXPECT_LT(std::sqrt(none.street_gauss2), 0.004);
  }
}

TEST(FieldResidual, NoCorrelationLengthWhereTheFieldHoldsBeyondTheStraights) {
  // Correlated over 2 km: within 150 m the semivariogram only rises, no sill to fit.
  const FieldResidualStats st = AnalyseFieldResidual(TownDrive(2000, 0.01, 0.0005, 0, 4));
  EXPECT_TRUE(std::isnan(st.correlation_m));
  EXPECT_TRUE(std::isnan(st.sill_gauss2));
  EXPECT_TRUE(std::isfinite(st.sd_across_gauss));
}

TEST(FieldResidual, WhiteNoiseHasNoLengthBeyondTheFirstBin) {
  const FieldResidualStats st = AnalyseFieldResidual(TownDrive(1e-6, 0.0, 0.005, 0, 5));
  // gamma is flat at sigma^2: whatever split of nugget and sill, the model at the first bin
  // already holds it, so any length found is below the bin width.
  if (std::isfinite(st.correlation_m)) {
    EXPECT_LT(st.correlation_m, 2.5);
  }
  ASSERT_FALSE(st.semivariance_gauss2.empty());
  for (double g : st.semivariance_gauss2) EXPECT_NEAR(std::sqrt(g), 0.005, 0.0007);
  EXPECT_NEAR(st.sd_across_gauss, 0.005, 0.0005);
}

TEST(FieldResidual, SamplesLeftOutDoNotCount) {
  std::vector<FieldResidualSample> s = TownDrive(20, 0.01, 0.002, 0, 6);
  const FieldResidualStats clean = AnalyseFieldResidual(s);
  // Transient fields of 0.2 G every 500 m, left out.
  for (size_t i = 0; i < s.size(); i += 250)
    for (size_t j = i; j < std::min(s.size(), i + 10); ++j) {
      s[j].across_gauss += 0.2;
      s[j].along_gauss -= 0.2;
      s[j].used = false;
    }
  const FieldResidualStats st = AnalyseFieldResidual(s);
  EXPECT_LT(st.samples, clean.samples);
  EXPECT_NEAR(st.sd_across_gauss, clean.sd_across_gauss, 0.001);
  EXPECT_NEAR(st.correlation_m, clean.correlation_m, 0.3 * clean.correlation_m);
  // Used, they would dominate the semivariogram.
  for (FieldResidualSample& x : s) x.used = true;
  EXPECT_GT(AnalyseFieldResidual(s).semivariance_gauss2.front(),
            4 * clean.semivariance_gauss2.front());
}

TEST(FieldResidual, StopsAndTurnsGiveNoPairs) {
  std::vector<FieldResidualSample> s = TownDrive(20, 0.01, 0.002, 0, 7, 2000);
  // Standing (below the speed for pairs) or always turning: no semivariogram, no fit.
  std::vector<FieldResidualSample> still = s, turning = s;
  for (FieldResidualSample& x : still) x.speed_m_s = 0.5;
  for (size_t i = 0; i < turning.size(); ++i) turning[i].heading_rad = 0.1 * i;
  for (const auto& v : {still, turning}) {
    const FieldResidualStats st = AnalyseFieldResidual(v);
    EXPECT_TRUE(st.lag_m.empty());
    EXPECT_TRUE(std::isnan(st.correlation_m));
    EXPECT_TRUE(std::isfinite(st.sd_across_gauss));
  }
  EXPECT_EQ(AnalyseFieldResidual({}).samples, 0u);
  EXPECT_TRUE(std::isnan(AnalyseFieldResidual({}).sd_across_gauss));
}

}  // namespace
}  // namespace navfuse
