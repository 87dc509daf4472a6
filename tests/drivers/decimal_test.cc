// ReadPlainDecimal gives the double std::from_chars gives, bit for bit, on every plain decimal,
// and leaves everything else to from_chars.
#include "drivers/decimal.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <random>
#include <string>

namespace navfuse {
namespace {

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

void ExpectAsFromChars(const std::string& s) {
  double fast = 0, general = 0;
  ASSERT_TRUE(ReadPlainDecimal(s, &fast)) << s;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), general);
  ASSERT_EQ(ec, std::errc()) << s;
  ASSERT_EQ(ptr, s.data() + s.size()) << s;
  EXPECT_EQ(Bits(fast), Bits(general)) << s;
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

TEST(ReadPlainDecimal, LeavesOtherNumbersAndTextToFromChars) {
  for (const char* s :
       {"", "-", ".5", "5.", "+1", "1e5", "1.5E-3", "inf", "nan", "0x1p3", "1.2.3", " 1", "1 ",
        "1,5", "1234567890123456", "0.1234567890123456", "1711303746.5309517", "--1"}) {
    double v = 42;
    EXPECT_FALSE(ReadPlainDecimal(s, &v)) << s;
    EXPECT_EQ(v, 42) << s;
  }
}

}  // namespace
}  // namespace navfuse
