// ReadPlainDecimal gives the double std::from_chars gives, bit for bit, on every plain decimal
// of up to 19 digits, and leaves everything else to from_chars.
#include "drivers/decimal.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::DoubleBits;

void ExpectAsFromChars(const std::string& s) {
  double fast = 0, general = 0;
  ASSERT_TRUE(ReadPlainDecimal(s, &fast)) << s;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), general);
  ASSERT_EQ(ec, std::errc()) << s;
  ASSERT_EQ(ptr, s.data() + s.size()) << s;
  EXPECT_EQ(DoubleBits(fast), DoubleBits(general)) << s;
}

TEST(ReadPlainDecimal, SameDoubleAsFromCharsOnRandomDecimals) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 200000; ++n) {
    const int before = 1 + static_cast<int>(rng() % 8);
    const int after = static_cast<int>(rng() % (16 - before));
    std::string s = rng() % 2 ? "-" : "";
    for (int i = 0; i < before; ++i) s += static_cast<char>('0' + rng() % 10);
    if (after > 0) s += '.';
    for (int i = 0; i < after; ++i) s += static_cast<char>('0' + rng() % 10);
    ExpectAsFromChars(s);
  }
}

TEST(ReadPlainDecimal, SameDoubleAsFromCharsOnTheRecordingsNumbers) {
  for (const char* s : {"0", "-0", "-0.000", "1711303746.53095", "0.0938", "-9.885", "0.000486",
                        "180907.000", "4220.2340", "07105.3704", "-33.8", "999999999999999",
                        "0.00000000000001", "9.99999999999999"}) {
    ExpectAsFromChars(s);
  }
}

// Receive times of bag exports (17 digits) and the rest of the 16-19 digit decimals: above 2^53
// the quotient is corrected, not read by Clinger's fast path.
TEST(ReadPlainDecimal, SameDoubleAsFromCharsOnLongDecimals) {
  std::mt19937_64 rng(8);
  for (int n = 0; n < 300000; ++n) {
    const int digits = 16 + static_cast<int>(rng() % 4);
    const int before = 1 + static_cast<int>(rng() % digits);
    std::string s = rng() % 2 ? "-" : "";
    s += static_cast<char>('1' + rng() % 9);
    for (int i = 1; i < digits; ++i) {
      if (i == before) s += '.';
      s += static_cast<char>('0' + rng() % 10);
    }
    ExpectAsFromChars(s);
  }
  for (int n = 0; n < 100000; ++n) {  // stamps as exports write them
    std::string s = "17" + std::to_string(10000000 + rng() % 90000000) + ".";
    const int decimals = 1 + static_cast<int>(rng() % 9);
    for (int i = 0; i < decimals; ++i) s += static_cast<char>('0' + rng() % 10);
    ExpectAsFromChars(s);
  }
}

// Decimals exactly halfway between two doubles (ties to even), and next to powers of two, where
// the step down is half the step up.
TEST(ReadPlainDecimal, SameDoubleAsFromCharsOnTiesAndBinadeEdges) {
  std::mt19937_64 rng(9);
  char b[64];
  for (int n = 0; n < 100000; ++n) {
    // Integers halfway between doubles in [2^53, 2^63) (ulp 2 .. 1024).
    const int binade = 53 + static_cast<int>(rng() % 10);
    const uint64_t low = (uint64_t{1} << binade) + ((rng() >> 12) << (binade - 52));
    ExpectAsFromChars(std::to_string(low + (uint64_t{1} << (binade - 53))));
    // Halfway between doubles in [2^49, 1e15) (ulp 2^-3), in units of 2^-4 = 0.0625.
    const uint64_t sixteenths = 2 * ((uint64_t{1} << 52) + rng() % 3496000000000000) + 1;
    std::snprintf(b, sizeof b, "%llu.%04llu", static_cast<unsigned long long>(sixteenths / 16),
                  static_cast<unsigned long long>(sixteenths % 16 * 625));
    ExpectAsFromChars(b);
  }
  for (int p = -10; p < 63; ++p) {
    const double two = std::ldexp(1.0, p);
    for (double v : {std::nextafter(two, 0.0), two, std::nextafter(two, 1e300)}) {
      for (int decimals = 0; decimals <= 18; ++decimals) {
        std::snprintf(b, sizeof b, "%.*f", decimals, v);
        std::string s = b;
        if (s.size() - (s.find('.') != std::string::npos) <= 19) ExpectAsFromChars(s);
      }
    }
  }
  for (const char* s : {"9007199254740993", "9007199254740993.0", "9007199254740995",
                        "18014398509481990", "7.999999999999999999", "8.000000000000000001",
                        "4503599627370495.75", "4503599627370496.25", "9999999999999999999",
                        "0.999999999999999999", "1711303746.5309517", "0.024775266647338867"}) {
    ExpectAsFromChars(s);
  }
}

TEST(ReadPlainDecimal, LeavesOtherNumbersAndTextToFromChars) {
  for (const char* s :
       {"", "-", ".5", "5.", "+1", "1e5", "1.5E-3", "inf", "nan", "0x1p3", "1.2.3", " 1", "1 ",
        "1,5", "12345678901234567890", "0.1234567890123456789", "1711303746.530951712345", "--1"}) {
    double v = 42;
    EXPECT_FALSE(ReadPlainDecimal(s, &v)) << s;
    EXPECT_EQ(v, 42) << s;
  }
}

}  // namespace
}  // namespace navfuse
