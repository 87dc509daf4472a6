// Plain decimals ("-71.0895", "0.000486", "1711303746.5309517"), the numbers of sentences and CSV
// cells, read without std::from_chars' general algorithm. Up to 19 digits the digits are one
// integer w and the value is w / 10^k. Below 2^53, Clinger's fast path: w and 10^k (k <= 22)
// are exact doubles and one division of them is correctly rounded. Above (the 17-digit receive
// times of bag exports), the quotient of the doubles is within two units in the last place and
// is corrected by comparing w / 10^k with the halfway points to its neighbours exactly, in
// 128-bit integers. Either way the result is the nearest double to the decimal, ties to even,
// which from_chars gives too.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

namespace navfuse {

namespace decimal_detail {

// The nearest double to w / 10^k (ties to even) for w >= 2^53, w < 10^19, k <= 19; false where
// the correction did not settle (it settles in at most two steps; the caller then asks
// from_chars).
inline bool NearestOfLargeQuotient(uint64_t w, int k, double* v) {
  using u128 = unsigned __int128;
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,
                                      1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19};
  u128 pow10 = 1;
  for (int i = 0; i < k; ++i) pow10 *= 10;
  double d = static_cast<double>(w) / kPow10[k];
  for (int step = 0; step < 4; ++step) {
    uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    const uint64_t m = (bits & ((uint64_t{1} << 52) - 1)) | (uint64_t{1} << 52);
    const int e = biased - 1075;  // d = m 2^e; w / 10^k >= 2^53 / 10^19 > 2^-11, so e > -64
    // x = w / 10^k and d in units of 2^min(e, 0) / 10^k: exact, below 2^128.
    u128 x = w, at_d = static_cast<u128>(m) * pow10, ulp = pow10;
    if (e < 0) {
      x <<= -e;
    } else {
      at_d <<= e;
      ulp <<= e;
    }
    // d is nearest when x is within half the step to the neighbour on x's side (the step down
    // from the bottom of a binade is half an ulp); a tie keeps an even m.
    const bool above = x > at_d;
    const u128 gap = above ? x - at_d : at_d - x;
    const u128 gap_in_steps = above || m != (uint64_t{1} << 52) ? 2 * gap : 4 * gap;
    if (gap_in_steps < ulp || (gap_in_steps == ulp && (m & 1) == 0)) {
      *v = d;
      return true;
    }
    d = std::nextafter(d, above ? std::numeric_limits<double>::infinity() : 0.0);
  }
  return false;
}

}  // namespace decimal_detail

// True, with *v set, when s is an optional '-', digits, and optionally '.' and more digits
// (19 digits at most in all); false, *v untouched, for anything else (exponents, '+', more
// digits, "inf", text), which the caller reads with std::from_chars.
inline bool ReadPlainDecimal(std::string_view s, double* v) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,
                                      1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19};
  const char* p = s.data();
  const char* const end = p + s.size();
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  const char* const first = p;
  uint64_t mantissa = 0;
  // Digits up to '.', then the decimals: at most 19 in all, each part at least one digit.
  for (; p != end && static_cast<unsigned>(*p - '0') <= 9; ++p)
    mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
  const char* const point = p;
  if (point == first) return false;  // ".5", "-", ""
  int k = 0;
  if (p != end && *p == '.') {
    const char* const decimals = ++p;
    for (; p != end && static_cast<unsigned>(*p - '0') <= 9; ++p)
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
    k = static_cast<int>(p - decimals);
    if (k == 0) return false;  // "5."
  }
  // The digit count is checked after the loops: more than 19 may have wrapped the mantissa,
  // but then the decimal goes to from_chars anyway.
  if (p != end || (point - first) + k > 19) return false;
  double x;
  if (mantissa < (uint64_t{1} << 53)) {
    x = static_cast<double>(mantissa) / kPow10[k];
  } else if (!decimal_detail::NearestOfLargeQuotient(mantissa, k, &x)) {
    return false;
  }
  *v = negative ? -x : x;
  return true;
}

}  // namespace navfuse
