#include "estimator/common/text_output.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::navfuse::testing::Slurp;
using ::navfuse::testing::TempDir;

std::string Printf(const char* format, int precision, double v) {
  std::vector<char> buf(std::snprintf(nullptr, 0, format, precision, v) + 1);
  std::snprintf(buf.data(), buf.size(), format, precision, v);
  return buf.data();
}

std::string Fixed(double v, int decimals) {
  std::string s = "x";  // appended to, not replaced
  AppendFixed(&s, v, decimals);
  return s.substr(1);
}

std::string General(double v, int digits) {
  std::string s = "x";
  AppendGeneral(&s, v, digits);
  return s.substr(1);
}

// Values where formatting goes wrong: signs, zeros, halves at every decimal (exact ties and
// the doubles just beside them), powers of ten, the ends of the double range, non-finite.
std::vector<double> EdgeValues() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v = {0.0,
                           -0.0,
                           nan,
                           -nan,
                           inf,
                           -inf,
                           DBL_MAX,
                           -DBL_MAX,
                           DBL_MIN,
                           5e-324,
                           -5e-324,
                           1e300,
                           1e22,
                           1e21,
                           1e16,
                           9007199254740993.0,
                           0.1,
                           0.5,
                           1.5,
                           2.5,
                           0.125,
                           0.375,
                           2.675,
                           1.005,
                           -1.005,
                           0.045,
                           1e-7,
                           -4.9999e-5,
                           42.337233330000004,
                           -71.08951319,
                           1711303183.227360001,
                           359.99995,
                           -0.00004,
                           123456789.123456789};
  for (int d = 0; d <= 12; ++d) {
    const double half = 0.5 * std::pow(10.0, -d);
    for (double base : {0.0, 1.0, 7.0, 42.0, 1711303183.0}) {
      const double x = base + half;
      for (double y : {x, std::nextafter(x, 0.0), std::nextafter(x, 1e300)}) {
        v.push_back(y);
        v.push_back(-y);
      }
    }
  }
  return v;
}

TEST(TextOutputTest, FixedIsWhatPrintfWritesOnEdgeValues) {
  for (double v : EdgeValues())
    for (int decimals = 0; decimals <= 17; ++decimals)
      ASSERT_EQ(Fixed(v, decimals), Printf("%.*f", decimals, v)) << v << " " << decimals;
}

TEST(TextOutputTest, GeneralIsWhatPrintfWritesOnEdgeValues) {
  for (double v : EdgeValues())
    for (int digits = 0; digits <= 17; ++digits)
      ASSERT_EQ(General(v, digits), Printf("%.*g", digits, v)) << v << " " << digits;
}

TEST(TextOutputTest, FixedAndGeneralMatchPrintfOnRandomDoubles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-180.0, 180.0), metres(-2e4, 2e4);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int i = 0; i < 200000; ++i) {
    double v;
    switch (i % 4) {
      case 0: {  // any bit pattern: every exponent, subnormals, NaN payloads
        const uint64_t bits = rng();
        std::memcpy(&v, &bits, sizeof v);
        break;
      }
      case 1:
        v = coordinate(rng);
        break;
      case 2:
        v = metres(rng) * std::pow(10.0, exponent(rng));
        break;
      default:
        v = 1.7e9 + metres(rng) / 7.0;  // Unix seconds
    }
    const int decimals = static_cast<int>(rng() % 13);
    const int digits = 1 + static_cast<int>(rng() % 17);
    ASSERT_EQ(Fixed(v, decimals), Printf("%.*f", decimals, v)) << v << " " << decimals;
    ASSERT_EQ(General(v, digits), Printf("%.*g", digits, v)) << v << " " << digits;
  }
}

TEST(TextOutputTest, FixedBeyondToCharsBufferStillMatchesPrintf) {
  EXPECT_EQ(Fixed(DBL_MAX, 60), Printf("%.*f", 60, DBL_MAX));
  EXPECT_EQ(Fixed(1.0 / 3.0, 80), Printf("%.*f", 80, 1.0 / 3.0));
}

TEST(TextOutputTest, WritesTheFileAndNamesAPathItCannotWrite) {
  TempDir dir;
  const std::string text = std::string("a,b\n1,2\n") + std::string(1, '\0') + "tail";
  ASSERT_TRUE(WriteTextFile(dir.File("t.csv"), text).ok());
  EXPECT_EQ(Slurp(dir.File("t.csv")), text);
  ASSERT_TRUE(WriteTextFile(dir.File("t.csv"), "short").ok());  // replaced, not appended
  EXPECT_EQ(Slurp(dir.File("t.csv")), "short");
  const std::string missing = dir.File("no/such/folder/t.csv");
  const Status st = WriteTextFile(missing, text);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find(missing), std::string::npos) << st.message();
}

}  // namespace
}  // namespace navfuse
