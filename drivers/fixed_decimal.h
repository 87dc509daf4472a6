// A double rounded to a number of decimals, as printf's "%.Nf" rounds it (the exact binary value,
// ties to even), computed in integers instead of by std::to_chars' general algorithm. The
// rounded value is a count of 10^-N units; the double a reader gets back from the printed text
// is that count divided by 10^N (Clinger's fast path: both are exact doubles below 2^53).
#pragma once

#include <cstdint>
#include <cstring>

namespace navfuse {

// The largest count of units the fast path gives: every count below is an exact double.
constexpr uint64_t kMaxFixedUnits = uint64_t{1} << 53;

// 10^n as an integer, n in 0..19.
inline uint64_t Pow10Integer(int n) {
  static constexpr uint64_t kPow10[] = {1,
                                        10,
                                        100,
                                        1000,
                                        10000,
                                        100000,
                                        1000000,
                                        10000000,
                                        100000000,
                                        1000000000,
                                        10000000000,
                                        100000000000,
                                        1000000000000,
                                        10000000000000,
                                        100000000000000,
                                        1000000000000000,
                                        10000000000000000,
                                        100000000000000000,
                                        1000000000000000000,
                                        10000000000000000000u};
  return kPow10[n];
}

// True, with *units = |v| 10^decimals rounded to an integer (ties to even), when v is finite,
// decimals is 0..15 and the count is below kMaxFixedUnits; false, *units untouched, otherwise
// (the caller formats those with to_chars or printf). The sign is left to the caller
// (std::signbit), as printf prints "-0.000" for a small negative v.
inline bool RoundToDecimals(double v, int decimals, uint64_t* units) {
  if (decimals < 0 || decimals > 15) return false;
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  uint64_t mantissa = bits & ((uint64_t{1} << 52) - 1);
  if (biased == 0x7ff) return false;  // inf, nan
  int exponent = -1074;               // |v| = mantissa 2^exponent
  if (biased != 0) {
    mantissa |= uint64_t{1} << 52;
    exponent = biased - 1075;
  }
  if (mantissa == 0) {
    *units = 0;
    return true;
  }
  // mantissa 10^decimals < 2^53 10^15 < 2^103: exact in 128 bits.
  using u128 = unsigned __int128;
  const u128 scaled = static_cast<u128>(mantissa) * Pow10Integer(decimals);
  u128 count;
  if (exponent > 0) {
    return false;  // |v| >= 2^53
  } else if (exponent == 0) {
    count = scaled;
  } else if (-exponent >= 105) {
    count = 0;  // below 2^-2 units: rounds to 0
  } else {
    const int shift = -exponent;
    count = scaled >> shift;
    const u128 rest = scaled - (count << shift);
    const u128 half = static_cast<u128>(1) << (shift - 1);
    if (rest > half || (rest == half && (count & 1) != 0)) ++count;
  }
  if (count >= kMaxFixedUnits) return false;
  *units = static_cast<uint64_t>(count);
  return true;
}

// The double that reading the printed text of a rounded count gives: units / 10^decimals,
// negative when `negative` (from_chars reads "-0.000" as -0.0).
inline double FixedUnitsValue(uint64_t units, int decimals, bool negative) {
  const double x = static_cast<double>(units) / static_cast<double>(Pow10Integer(decimals));
  return negative ? -x : x;
}

// Writes printf's "%+0<width>.<precision>f" of a rounded count at out (sign always, zeros after
// it up to the width) and returns the end: at most max(width, 18) bytes for a count below
// kMaxFixedUnits.
inline char* WriteSignedFixed(uint64_t units, bool negative, int width, int precision, char* out) {
  int digits = 1;  // the count's, at least precision + 1 (a leading "0.")
  while (digits < 19 && units >= Pow10Integer(digits)) ++digits;
  if (digits <= precision) digits = precision + 1;
  const int length = digits + (precision > 0);
  *out++ = negative ? '-' : '+';
  for (int pad = width - 1 - length; pad > 0; --pad) *out++ = '0';
  char* const end = out + length;
  char* at = end;
  for (int i = 0; i < digits; ++i) {
    if (i == precision && precision > 0) *--at = '.';
    *--at = static_cast<char>('0' + units % 10);
    units /= 10;
  }
  return end;
}

}  // namespace navfuse
