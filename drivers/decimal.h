// Plain decimals ("-71.0895", "0.000486", "180907.000"), the numbers of sentences and CSV cells,
// read without std::from_chars' general algorithm. Clinger's fast path: an integer of at most 15
// digits and a power of ten up to 1e22 are exact doubles, and one division of them is correctly
// rounded, so the result is the nearest double to the decimal, which from_chars gives too.
#pragma once

#include <cstdint>
#include <string_view>

namespace navfuse {

// True, with *v set, when s is an optional '-', digits, and optionally '.' and more digits
// (15 digits at most in all); false, *v untouched, for anything else (exponents, '+', more
// digits, "inf", text), which the caller reads with std::from_chars.
inline bool ReadPlainDecimal(std::string_view s, double* v) {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  size_t i = 0;
  const bool negative = !s.empty() && s[0] == '-';
  if (negative) i = 1;
  uint64_t mantissa = 0;
  int digits = 0, before_point = 0, after_point = -1;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      mantissa = mantissa * 10 + static_cast<uint64_t>(c - '0');
      if (++digits > 15) return false;
      if (after_point < 0) {
        ++before_point;
      } else {
        ++after_point;
      }
    } else if (c == '.' && after_point < 0) {
      after_point = 0;
    } else {
      return false;
    }
  }
  if (before_point == 0 || after_point == 0) return false;  // ".5", "5.", "-", ""
  double x = static_cast<double>(mantissa);
  if (after_point > 0) x /= kPow10[after_point];
  *v = negative ? -x : x;
  return true;
}

}  // namespace navfuse
