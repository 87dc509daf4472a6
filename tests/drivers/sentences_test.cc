#include "drivers/sentences.h"

#include <gtest/gtest.h>

#include <cmath>

namespace navfuse {
namespace {

// Real sentences from the recordings (nu-s24-freecode23, nu-f25-rhoque-circles).
constexpr const char* kGga =
    "$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,2.0,0000*70";
constexpr const char* kVnymr =
    "$VNYMR,-041.462,-007.306,+000.696,-00.1057,-00.1457,+00.4661,-01.332,-00.125,-10.367,"
    "-00.000398,-00.003449,-00.000442*6D";

TEST(Sentences, ParsesRealGga) {
  SentenceResult r = ParseSentence(kGga);
  ASSERT_TRUE(r) << r.error;
  const auto& g = std::get<GgaSentence>(*r.sentence);
  EXPECT_EQ(g.talker, "GP");
  EXPECT_NEAR(g.time_of_day_s, 17 * 3600 + 59 * 60 + 43, 1e-9);
  EXPECT_NEAR(g.lat_deg, 42 + 20.2261 / 60, 1e-12);
  EXPECT_NEAR(g.lon_deg, -(71 + 5.3687 / 60), 1e-12);
  EXPECT_EQ(g.fix_quality, 2);
  EXPECT_EQ(g.satellites, 5);
  EXPECT_DOUBLE_EQ(g.hdop, 2.0);
  EXPECT_DOUBLE_EQ(g.alt_m, 10.5);
}

TEST(Sentences, ParsesRealVnymr) {
  SentenceResult r = ParseSentence(kVnymr);
  ASSERT_TRUE(r) << r.error;
  const auto& s = std::get<VnymrSentence>(*r.sentence).sample;
  EXPECT_NEAR(s.yaw_rad, -41.462 * M_PI / 180, 1e-12);
  EXPECT_NEAR(s.mag_gauss.z(), 0.4661, 1e-12);
  EXPECT_NEAR(s.accel_m_s2.z(), -10.367, 1e-12);
  EXPECT_NEAR(s.gyro_rad_s.y(), -0.003449, 1e-12);
}

TEST(Sentences, ToleratesWrappingAndGarbage) {
  for (std::string text :
       {std::string("b'") + kVnymr + "\\r\\n'", std::string("\x01\xff~~") + kVnymr,
        std::string(kVnymr) + "\r\n", std::string("  ") + kGga + "\n"}) {
    EXPECT_TRUE(ParseSentence(text)) << text << ": " << ParseSentence(text).error;
  }
}

TEST(Sentences, StripBytesReprLeavesTheSentence) {
  const std::string v = kVnymr;
  EXPECT_EQ(StripBytesRepr("b'" + v + "\\r\\n'"), v);
  EXPECT_EQ(StripBytesRepr("b\"" + v + "\\n\""), v);
  EXPECT_EQ(StripBytesRepr("b'" + v + "'"), v);
  // What a reader left after cutting the sentence at its '$'.
  EXPECT_EQ(StripBytesRepr(v + "\\r\\n'"), v);
  // Anything else as it is.
  for (std::string text : {v, std::string(kGga), std::string("bogus'"), std::string("b"),
                           std::string("$GPGGA,1,2\\r\\n"), std::string()})
    EXPECT_EQ(StripBytesRepr(text), text);
}

TEST(Sentences, RejectsBadChecksumTruncationAndFields) {
  std::string bad = kGga;
  bad[bad.size() - 1] = '1';
  EXPECT_NE(ParseSentence(bad).error.find("checksum mismatch"), std::string::npos);
  std::string truncated = std::string(kVnymr).substr(0, 60);
  EXPECT_FALSE(ParseSentence(truncated));
  EXPECT_FALSE(ParseSentence(""));
  EXPECT_FALSE(ParseSentence("hello world"));
  EXPECT_NE(ParseSentence(WithChecksum("$VNYMR,1,2,3")).error.find("fields"), std::string::npos);
  EXPECT_NE(
      ParseSentence(WithChecksum("$VNYMR,1,2,3,4,5,6,7,8,9,10,11,abc")).error.find("not a number"),
      std::string::npos);
  // Two sentences run together.
  EXPECT_FALSE(ParseSentence(std::string(kGga) + kVnymr));
}

TEST(Sentences, UncheckedChecksumAccepted) {
  std::string s = kVnymr;
  s.replace(s.size() - 2, 2, "XX");
  EXPECT_TRUE(ParseSentence(s));
}

TEST(Sentences, NoFixGgaIsNotAPosition) {
  SentenceResult r = ParseSentence(WithChecksum("$GPGGA,120000.00,,,,,0,00,99.99,,,,,,"));
  ASSERT_TRUE(r) << r.error;
  const auto& g = std::get<GgaSentence>(*r.sentence);
  EXPECT_TRUE(g.no_fix());
  EXPECT_FALSE(std::isfinite(g.lat_deg));
}

TEST(Sentences, AnyTalkerAndRmcVtg) {
  SentenceResult gn = ParseSentence(
      WithChecksum("$GNGGA,010203.50,4220.2261,N,07105.3687,W,1,12,0.9,12.0,M,-33.8,M,,"));
  ASSERT_TRUE(gn) << gn.error;
  EXPECT_EQ(std::get<GgaSentence>(*gn.sentence).talker, "GN");
  SentenceResult rmc = ParseSentence(
      WithChecksum("$GLRMC,010203.50,A,4220.2261,N,07105.3687,W,10.0,123.4,240324,,,A"));
  ASSERT_TRUE(rmc) << rmc.error;
  const auto& m = std::get<RmcSentence>(*rmc.sentence);
  EXPECT_TRUE(m.valid);
  EXPECT_NEAR(m.speed_m_s, 10.0 * 1852.0 / 3600.0, 1e-9);
  EXPECT_EQ(m.year, 2024);
  EXPECT_EQ(m.month, 3);
  EXPECT_EQ(m.day, 24);
  SentenceResult vtg = ParseSentence(WithChecksum("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K,A"));
  ASSERT_TRUE(vtg) << vtg.error;
  EXPECT_NEAR(std::get<VtgSentence>(*vtg.sentence).speed_m_s, 10.2 / 3.6, 1e-9);
  SentenceResult gsv = ParseSentence(WithChecksum("$GPGSV,3,1,11,03,03,111,00,04,15,270,00"));
  ASSERT_TRUE(gsv);
  EXPECT_TRUE(std::holds_alternative<OtherSentence>(*gsv.sentence));
}

TEST(Sentences, EncodeParsesBackWithValidChecksum) {
  ImuSample s;
  s.yaw_rad = -0.5;
  s.pitch_rad = 0.01;
  s.roll_rad = -0.02;
  s.mag_gauss = {0.3535, 0.1071, -0.104};
  s.accel_m_s2 = {0.107, 0.545, -9.926};
  s.gyro_rad_s = {0.000383, 0.000857, -0.000568};
  std::string line = EncodeVnymr(s);
  SentenceResult r = ParseSentence(line);
  ASSERT_TRUE(r) << line << ": " << r.error;
  const auto& back = std::get<VnymrSentence>(*r.sentence).sample;
  EXPECT_NEAR(back.yaw_rad, -0.5, 1e-5);
  EXPECT_NEAR(back.mag_gauss.x(), 0.3535, 1e-9);
  EXPECT_NEAR(back.gyro_rad_s.z(), -0.000568, 1e-9);

  GpsFix f;
  f.t_s = 1711303183.2;
  f.lat_deg = 42.337101666;
  f.lon_deg = -71.089478333;
  f.alt_m = 10.5;
  f.hdop = 2.0;
  f.satellites = 5;
  f.speed_m_s = 3.0;
  f.course_deg = 271.5;
  SentenceResult g = ParseSentence(EncodeGga(f));
  ASSERT_TRUE(g) << EncodeGga(f);
  EXPECT_NEAR(std::get<GgaSentence>(*g.sentence).lat_deg, f.lat_deg, 1e-9);
  EXPECT_NEAR(std::get<GgaSentence>(*g.sentence).lon_deg, f.lon_deg, 1e-9);
  SentenceResult m = ParseSentence(EncodeRmc(f));
  ASSERT_TRUE(m) << EncodeRmc(f);
  EXPECT_NEAR(std::get<RmcSentence>(*m.sentence).speed_m_s, 3.0, 1e-3);
  EXPECT_EQ(std::get<RmcSentence>(*m.sentence).year, 2024);
}

// Values too large for any fixed buffer (a garbled CSV cell) are written whole, not cut into a
// different number.
TEST(Sentences, HugeValuesEncodeWhole) {
  ImuSample s;
  s.yaw_rad = s.pitch_rad = s.roll_rad = 0;
  s.mag_gauss = {1e30, -1e30, 1e30};
  s.accel_m_s2 = {1e30, 1e30, -1e30};
  s.gyro_rad_s = {1e30, 1e30, 1e30};
  const std::string line = EncodeVnymr(s);
  SentenceResult r = ParseSentence(line);
  ASSERT_TRUE(r) << line << ": " << r.error;
  const auto& back = std::get<VnymrSentence>(*r.sentence).sample;
  EXPECT_NEAR(back.gyro_rad_s.z() / 1e30, 1.0, 1e-12);
  EXPECT_NEAR(back.mag_gauss.y() / -1e30, 1.0, 1e-12);

  GpsFix f;
  f.t_s = 1711303183.2;
  f.lat_deg = 42.3371;
  f.lon_deg = -71.0894;
  f.alt_m = 1e25;
  f.hdop = 1e25;
  SentenceResult g = ParseSentence(EncodeGga(f));
  ASSERT_TRUE(g) << EncodeGga(f) << ": " << g.error;
  EXPECT_NEAR(std::get<GgaSentence>(*g.sentence).alt_m / 1e25, 1.0, 1e-12);
}

TEST(Sentences, ChecksumOfKnownSentence) {
  // From the freecode23 log: *70.
  EXPECT_EQ(
      NmeaChecksum("GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,2.0,0000"),
      0x70);
}

}  // namespace
}  // namespace navfuse
