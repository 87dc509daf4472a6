// Inputs the libFuzzer targets (tests/fuzz, scripts/fuzz.sh) found to crash a reader or to hit
// undefined behaviour, cut down to the bytes that matter. Each asserts that the reader now
// returns an error or a sane result. Under scripts/sanitize.sh they also check that no
// sanitizer fires.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>

#include "drivers/drive_builder.h"
#include "drivers/recording.h"
#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::TempDir;

constexpr const char* kVnymr =
    "$VNYMR,-041.462,-007.306,+000.696,-00.1057,-00.1457,+00.4661,-01.332,-00.125,-10.367,"
    "-00.000398,-00.003449,-00.000442*6D";

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// "$<body>*<checksum>" with the right checksum, so that only the field under test is wrong.
std::string WithChecksum(const std::string& body) {
  unsigned x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char b[4];
  std::snprintf(b, sizeof b, "%02X", x & 0xFF);
  return "$" + body + "*" + b;
}

// fuzz_drive_log: twelve digits of seconds overflowed int64 nanoseconds (signed overflow in
// ParseTimeNs). Such a line is now rejected as a malformed drive log line.
TEST(FuzzRegressions, DriveLogTimeBeyondInt64NanosecondsIsRejected) {
  TempDir dir;
  std::string path = dir.File("overflow.log");
  Write(path, std::string("# navfuse drive log 1\n1711303200.000713117 imu ") + kVnymr +
                  "\n17113032001.5 imu " + kVnymr + "\n");
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 1u);
  EXPECT_NEAR(d.imu[0].t_s, 1711303200.000713, 1e-5);
  ASSERT_EQ(d.rejects.size(), 1u);
  EXPECT_EQ(d.rejects[0].line, 3);
  EXPECT_NE(d.rejects[0].reason.find("drive log line"), std::string::npos) << d.rejects[0].reason;
}

// fuzz_sentence: a GGA fix quality of -2e33 was cast to int (undefined) before the range check.
TEST(FuzzRegressions, GgaFixQualityOrSatellitesFarOutOfRangeIsAnError) {
  SentenceResult q = ParseSentence(
      WithChecksum("GPGGA,175943.000,4220.2261,N,07105.3687,W,-2222222222222222222222222222222200,"
                   "05,2.0,10.5,M,-33.8,M,,"));
  EXPECT_FALSE(q);
  EXPECT_NE(q.error.find("fix quality out of range"), std::string::npos) << q.error;
  SentenceResult s = ParseSentence(
      WithChecksum("GPGGA,175943.000,4220.2261,N,07105.3687,W,2,1e30,2.0,10.5,M,-33.8,M,,"));
  EXPECT_FALSE(s);
  EXPECT_NE(s.error.find("satellites out of range"), std::string::npos) << s.error;
  // The same sentence with sane numbers still parses.
  EXPECT_TRUE(ParseSentence(
      WithChecksum("GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,,")));
}

// fuzz_sentence: a VNYMR pitch of 3.3e37 deg (unchecked "*xx" checksum) parsed, and its
// encoding no longer fit the encoder's buffer, so the re-encoded sentence did not parse. Yaw,
// pitch and roll far out of range are now an error naming the field.
TEST(FuzzRegressions, VnymrAttitudeFarOutOfRangeIsAnError) {
  SentenceResult r =
      ParseSentence("$VNYMR,5,3333333355555555555555555553333333310,0,0,6,4,0,7,.7,0,5,20*xx");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error.find("VNYMR pitch 3333333355555555555555555553333333310 deg out of range"),
            std::string::npos)
      << r.error;
  EXPECT_FALSE(ParseSentence("$VNYMR,1e9,0,0,0.2,0,0.4,0,0,-9.8,0,0,0*xx"));
  EXPECT_FALSE(ParseSentence("$VNYMR,0,0,-400,0.2,0,0.4,0,0,-9.8,0,0,0*xx"));
  EXPECT_FALSE(ParseSentence("$VNYMR,0,90.5,0,0.2,0,0.4,0,0,-9.8,0,0,0*xx"));
  // At the limits the sentence parses and encodes into one that parses.
  SentenceResult ok = ParseSentence("$VNYMR,-180,90,180,0.2,0,0.4,0,0,-9.8,0,0,0*xx");
  ASSERT_TRUE(ok);
  EXPECT_TRUE(ParseSentence(EncodeVnymr(std::get<VnymrSentence>(*ok.sentence).sample)));
}

// fuzz_text_log: a leading time of 1e16 (read as microseconds: 1e10 s, year 2286) overflowed
// int64 nanoseconds; llround gave INT64_MIN, which then overflowed again in the drive builder's
// "time went backwards" message. Such a time is now no timestamp: the line counts as an untimed
// line in a timed file and takes the time of the line before it.
TEST(FuzzRegressions, TextLogTimeBeyondInt64NanosecondsIsNoTimestamp) {
  TempDir dir;
  std::string path = dir.File("overflow.txt");
  Write(path, std::string("1711303200.000713117 ") + kVnymr + "\n1711303200.025902242 " + kVnymr +
                  "\n1e16 " + kVnymr + "\n");
  Drive d;
  Status st = ReadRecordings({path}, ReadOptions{}, &d);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(d.imu.size(), 3u);
  for (const auto& s : d.imu) {
    EXPECT_GE(s.t_s, 1711303200.0);
    EXPECT_LE(s.t_s, 1711303200.03);
  }
  EXPECT_EQ(d.time_backwards, 0u);
}

// The drive builder's ordering check subtracted two receive times in int64; with one of them
// near INT64_MIN (any reader's extreme time) that overflowed. It now says how far back in
// doubles, and the sample is kept as received.
TEST(FuzzRegressions, ExtremeReceiveTimeGoingBackwardsIsNoted) {
  Drive d;
  DriveBuilder b(&d);
  SourceRef where{"extreme.txt", 1};
  b.AddSentence(1711303200000000000LL, kVnymr, where);
  where.line = 2;
  b.AddSentence(std::numeric_limits<int64_t>::min() + 1, kVnymr, where);
  b.Finish();
  ASSERT_EQ(d.imu.size(), 2u);
  EXPECT_EQ(d.time_backwards, 1u);
  bool noted = false;
  for (const auto& n : d.notes) noted |= n.find("earlier than at line 1") != std::string::npos;
  EXPECT_TRUE(noted);
}

}  // namespace
}  // namespace navfuse
