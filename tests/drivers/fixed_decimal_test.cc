// RoundToDecimals rounds as printf's "%.Nf" does, and EncodeVnymr's text and the sample it
// gives back are what printf writes and ParseSentence reads, bit for bit.
#include "drivers/fixed_decimal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::DoubleBits;

// printf's digits of |v| at `decimals`, without the point: the count RoundToDecimals gives.
std::string PrintfUnits(double v, int decimals) {
  char b[512];
  std::snprintf(b, sizeof b, "%.*f", decimals, std::fabs(v));
  std::string s;
  for (const char* c = b; *c; ++c) {
    if (*c != '.') s += *c;
  }
  const size_t first = s.find_first_not_of('0');
  return first == std::string::npos ? "0" : s.substr(first);
}

void ExpectAsPrintf(double v, int decimals) {
  uint64_t units = 0;
  if (!RoundToDecimals(v, decimals, &units)) {
    // Only counts of 2^53 and more are left to the general formatters.
    EXPECT_GE(std::fabs(v) * std::pow(10.0, decimals), 0.99 * static_cast<double>(kMaxFixedUnits))
        << v << " at " << decimals;
    return;
  }
  EXPECT_EQ(std::to_string(units), PrintfUnits(v, decimals)) << v << " at " << decimals;
}

TEST(RoundToDecimals, AsPrintfOnRandomDoubles) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> log_magnitude(-12.0, 17.0);
  for (int n = 0; n < 300000; ++n) {
    const double v = (rng() % 2 ? -1 : 1) * std::pow(10.0, log_magnitude(rng));
    ExpectAsPrintf(v, static_cast<int>(rng() % 16));
  }
}

TEST(RoundToDecimals, AsPrintfOnRandomBitPatterns) {
  std::mt19937_64 rng(12);
  for (int n = 0; n < 300000; ++n) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    ExpectAsPrintf(v, static_cast<int>(rng() % 16));
  }
}

// Binary fractions that lie exactly halfway between two counts round to the even one.
TEST(RoundToDecimals, TiesGoToEvenAsPrintf) {
  for (double v : {0.5, 1.5, 2.5, 0.125, 0.375, 0.0625, 1.0625, 2.4375, 1e6 + 0.5, -0.125, -2.5,
                   0.00048828125, 4503599627370495.5}) {
    for (int decimals = 0; decimals <= 15; ++decimals) ExpectAsPrintf(v, decimals);
  }
  uint64_t units = 0;
  ASSERT_TRUE(RoundToDecimals(0.125, 2, &units));
  EXPECT_EQ(units, 12u);
  ASSERT_TRUE(RoundToDecimals(0.375, 2, &units));
  EXPECT_EQ(units, 38u);
}

TEST(RoundToDecimals, EdgesAndRefusals) {
  uint64_t units = 7;
  ASSERT_TRUE(RoundToDecimals(0.0, 3, &units));
  EXPECT_EQ(units, 0u);
  ASSERT_TRUE(RoundToDecimals(-0.0, 3, &units));
  EXPECT_EQ(units, 0u);
  ASSERT_TRUE(RoundToDecimals(4.9e-324, 15, &units));  // the smallest subnormal
  EXPECT_EQ(units, 0u);
  ASSERT_TRUE(RoundToDecimals(9007199254740991.0, 0, &units));
  EXPECT_EQ(units, 9007199254740991u);
  units = 7;
  for (double v : {9007199254740992.0, 1e30, HUGE_VAL, -HUGE_VAL, std::nan("")}) {
    EXPECT_FALSE(RoundToDecimals(v, 0, &units)) << v;
  }
  EXPECT_FALSE(RoundToDecimals(1.0, 16, &units));
  EXPECT_FALSE(RoundToDecimals(1.0, -1, &units));
  EXPECT_EQ(units, 7u);
  EXPECT_EQ(DoubleBits(FixedUnitsValue(0, 3, true)), DoubleBits(-0.0));
}

// The VN-100's format as printf writes it, the reference EncodeVnymr must match.
std::string PrintfVnymr(const ImuSample& s) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  char b[1024];
  std::snprintf(b, sizeof b,
                "VNYMR,%+08.3f,%+08.3f,%+08.3f,%+08.4f,%+08.4f,%+08.4f,%+07.3f,%+07.3f,%+07.3f,"
                "%+09.6f,%+09.6f,%+09.6f",
                s.yaw_rad * kRadToDeg, s.pitch_rad * kRadToDeg, s.roll_rad * kRadToDeg,
                s.mag_gauss.x(), s.mag_gauss.y(), s.mag_gauss.z(), s.accel_m_s2.x(),
                s.accel_m_s2.y(), s.accel_m_s2.z(), s.gyro_rad_s.x(), s.gyro_rad_s.y(),
                s.gyro_rad_s.z());
  return WithChecksum(b);
}

// True when the encoder gave the sample itself.
bool ExpectSampleAsParsed(const ImuSample& s) {
  const EncodedVnymr e = EncodeVnymrAndSample(s);
  EXPECT_EQ(e.text, PrintfVnymr(s));
  EXPECT_EQ(e.text, EncodeVnymr(s));
  const SentenceResult r = ParseSentence(e.text);
  if (!r) {
    EXPECT_FALSE(e.sample) << e.text;  // the parser's reject stays the parser's
    return false;
  }
  if (!e.sample) return false;
  const ImuSample& parsed = std::get<VnymrSentence>(*r.sentence).sample;
  const ImuSample& direct = *e.sample;
  EXPECT_EQ(DoubleBits(direct.yaw_rad), DoubleBits(parsed.yaw_rad)) << e.text;
  EXPECT_EQ(DoubleBits(direct.pitch_rad), DoubleBits(parsed.pitch_rad)) << e.text;
  EXPECT_EQ(DoubleBits(direct.roll_rad), DoubleBits(parsed.roll_rad)) << e.text;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(DoubleBits(direct.mag_gauss[i]), DoubleBits(parsed.mag_gauss[i])) << e.text;
    EXPECT_EQ(DoubleBits(direct.accel_m_s2[i]), DoubleBits(parsed.accel_m_s2[i])) << e.text;
    EXPECT_EQ(DoubleBits(direct.gyro_rad_s[i]), DoubleBits(parsed.gyro_rad_s[i])) << e.text;
  }
  EXPECT_TRUE(std::isnan(direct.t_s));
  return true;
}

TEST(EncodeVnymrAndSample, TextAsPrintfAndSampleAsParsed) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> unit(0.0, 1.0);
  int direct = 0;
  for (int n = 0; n < 50000; ++n) {
    ImuSample s;
    // Each field at its own scale, now and then far outside the sentence's columns.
    const double scale = n % 100 == 0 ? 1e6 : 1.0;
    s.yaw_rad = 2.0 * unit(rng) * scale;
    s.pitch_rad = 0.3 * unit(rng) * scale;
    s.roll_rad = 0.3 * unit(rng) * scale;
    s.mag_gauss = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 0.4 * scale;
    s.accel_m_s2 = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 5.0 * scale;
    s.gyro_rad_s = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 0.2 * scale;
    direct += ExpectSampleAsParsed(s);
  }
  EXPECT_GE(direct, 49000);  // all but the far-out samples
}

TEST(EncodeVnymrAndSample, EdgesGoToTheParser) {
  ImuSample s;
  s.yaw_rad = s.pitch_rad = s.roll_rad = 0.0;
  s.mag_gauss = {-1e-9, 0.0, -0.0};  // "-0.0000" reads as -0.0
  s.accel_m_s2 = {0.0005, -0.0005, 0.0015};
  s.gyro_rad_s = {1e-7, -5e-7, 5e-7};
  EXPECT_TRUE(ExpectSampleAsParsed(s));
  s.mag_gauss = {1e30, 0.0, 0.0};  // beyond the fast rounding: the parser reads it
  EXPECT_TRUE(ParseSentence(EncodeVnymr(s)));
  EXPECT_FALSE(ExpectSampleAsParsed(s));
  s.mag_gauss = {0.0, 0.0, 0.0};
  s.pitch_rad = 2.0;  // 114.6 deg: rejected by the parser, no sample
  EXPECT_FALSE(ParseSentence(EncodeVnymr(s)));
  EXPECT_FALSE(ExpectSampleAsParsed(s));
}

}  // namespace
}  // namespace navfuse
