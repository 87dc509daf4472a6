// EncodeVnymrOnce reuses an encoding only for the same record with the same values.
#include "drivers/vnymr_memo.h"

#include <gtest/gtest.h>

namespace navfuse {
namespace {

ImuSample Sample(double gyro_z) {
  ImuSample s;
  s.yaw_rad = 0.5;
  s.pitch_rad = 0.01;
  s.roll_rad = -0.02;
  s.mag_gauss = {0.35, 0.1, -0.1};
  s.accel_m_s2 = {0.1, 0.5, -9.9};
  s.gyro_rad_s = {0.0004, 0.0008, gyro_z};
  return s;
}

TEST(VnymrMemo, KeepsAndReusesTheEncodingOfTheSameValues) {
  VnymrMemo memo;
  EXPECT_EQ(memo.Find("imu.csv"), nullptr);
  const EncodedVnymr first = EncodeVnymrOnce(Sample(0.001), 7, nullptr, memo.Table("imu.csv"));
  EXPECT_EQ(first.text, EncodeVnymr(Sample(0.001)));
  const VnymrMemo::FileTable* found = memo.Find("imu.csv");
  ASSERT_NE(found, nullptr);
  ASSERT_EQ(found->size(), 1u);
  // A kept entry with a marked text shows whether it was reused.
  VnymrMemo::FileTable marked = *found;
  marked.at(7).second.text = "reused";
  EXPECT_EQ(EncodeVnymrOnce(Sample(0.001), 7, &marked, nullptr).text, "reused");
  EXPECT_EQ(EncodeVnymrOnce(Sample(0.002), 7, &marked, nullptr).text,
            EncodeVnymr(Sample(0.002)));  // other values: encoded again
  EXPECT_EQ(EncodeVnymrOnce(Sample(0.001), 8, &marked, nullptr).text,
            EncodeVnymr(Sample(0.001)));  // other line
  ImuSample negative_zero = Sample(0.0);
  negative_zero.gyro_rad_s.z() = -0.0;  // writes "-0.000000": not the same as +0.0
  VnymrMemo::FileTable zero;
  EncodeVnymrOnce(Sample(0.0), 1, nullptr, &zero);
  EXPECT_EQ(EncodeVnymrOnce(negative_zero, 1, &zero, nullptr).text, EncodeVnymr(negative_zero));
}

}  // namespace
}  // namespace navfuse
