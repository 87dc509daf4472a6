// DropRepeatedGpsLines: one GGA (and RMC) line per fix in what a drive log is written from.
#include "drivers/repeated_lines.h"

#include <gtest/gtest.h>

#include "drivers/sentences.h"

namespace navfuse {
namespace {

constexpr int64_t kT0 = 1711303183000000000LL;
constexpr int64_t kSecond = 1000000000LL;

LogLine Gps(double t_s, const std::string& body) {
  return {kT0 + static_cast<int64_t>(t_s * 1e9), Stream::kGps, WithChecksum(body)};
}

TEST(DropRepeatedGpsLines, KeepsOneLinePerFixTimeAndPosition) {
  Drive d;
  const std::string gga = "$GPGGA,175943.000,4220.2261,N,07105.3687,W,1,05,2.0,10.5,M,-33.8,M,,";
  const std::string rmc = "$GPRMC,175943.000,A,4220.2261,N,07105.3687,W,0.5,90.0,240324,,";
  d.lines.push_back({kT0, Stream::kImu, "$VNYMR,1*XX"});
  d.lines.push_back(Gps(0.0, gga));
  d.lines.push_back(Gps(0.0, rmc));
  d.lines.push_back(Gps(0.01, gga));  // the same fix again
  d.lines.push_back(Gps(0.02, "$GNGGA" + gga.substr(6, 36) + ",1,11,0.9,10.6,M,,M,,"));  // too
  d.lines.push_back(Gps(0.03, rmc));
  d.lines.push_back({kT0 + kSecond / 2, Stream::kImu, "$VNYMR,1*XX"});
  d.lines.push_back(Gps(1.0, "$GPGGA,175944.000,4220.2261,N,07105.3687,W,1,05,2.0,10.5,M,,M,,"));
  d.lines.push_back(Gps(1.1, "$GPGGA,175944.000,4220.2262,N,07105.3687,W,1,05,2.0,10.5,M,,M,,"));
  d.lines.push_back(Gps(5.0, gga));  // beyond the window: a receiver replaying its last fix
  // No-fix sentences are counted one by one, repeated or not.
  d.lines.push_back(Gps(1.2, "$GPGGA,175944.000,,,,,0,00,,,M,,M,,"));
  d.lines.push_back(Gps(1.3, "$GPGGA,175944.000,,,,,0,00,,,M,,M,,"));
  d.lines.push_back(Gps(1.4, "$GPRMC,175944.000,V,4220.2261,N,07105.3687,W,,,240324,,"));
  d.lines.push_back(Gps(1.5, "$GPRMC,175944.000,V,4220.2261,N,07105.3687,W,,,240324,,"));
  d.lines.push_back(Gps(5.1, "$GPVTG,90.0,T,,M,0.5,N,0.9,K"));
  d.lines.push_back(Gps(5.2, "$GPVTG,90.0,T,,M,0.5,N,0.9,K"));
  d.comments = {{0, "top"}, {4, "before the GNGGA"}, {7, "before 175944"}, {16, "end"}};
  EXPECT_EQ(DropRepeatedGpsLines(&d), 3u);
  ASSERT_EQ(d.lines.size(), 13u);
  EXPECT_EQ(d.lines[1].text, WithChecksum(gga));
  EXPECT_EQ(d.lines[2].text, WithChecksum(rmc));
  EXPECT_EQ(d.lines[3].stream, Stream::kImu);
  EXPECT_NE(d.lines[4].text.find("175944.000,4220.2261"), std::string::npos);
  EXPECT_NE(d.lines[5].text.find("175944.000,4220.2262"), std::string::npos);
  EXPECT_EQ(d.lines[6].text, WithChecksum(gga));
  EXPECT_EQ(d.lines[8].text, d.lines[7].text);
  EXPECT_EQ(d.lines[10].text, d.lines[9].text);
  const std::vector<std::pair<size_t, std::string>> comments = {
      {0, "top"}, {3, "before the GNGGA"}, {4, "before 175944"}, {13, "end"}};
  EXPECT_EQ(d.comments, comments);
  EXPECT_EQ(DropRepeatedGpsLines(&d), 0u);
}

}  // namespace
}  // namespace navfuse
