#include "drivers/vnymr_memo.h"

#include <cstring>

namespace navfuse {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The values EncodeVnymrAndSample reads (not t_s), bit for bit.
bool SameEncoderInput(const ImuSample& a, const ImuSample& b) {
  if (!SameBits(a.yaw_rad, b.yaw_rad) || !SameBits(a.pitch_rad, b.pitch_rad) ||
      !SameBits(a.roll_rad, b.roll_rad))
    return false;
  for (int i = 0; i < 3; ++i) {
    if (!SameBits(a.mag_gauss[i], b.mag_gauss[i]) || !SameBits(a.accel_m_s2[i], b.accel_m_s2[i]) ||
        !SameBits(a.gyro_rad_s[i], b.gyro_rad_s[i]))
      return false;
  }
  return true;
}

}  // namespace

const VnymrMemo::FileTable* VnymrMemo::Find(const std::string& file) const {
  auto it = by_file_.find(file);
  return it == by_file_.end() ? nullptr : &it->second;
}

EncodedVnymr EncodeVnymrOnce(const ImuSample& s, int64_t line, const VnymrMemo::FileTable* found,
                             VnymrMemo::FileTable* keep) {
  if (found) {
    auto it = found->find(line);
    if (it != found->end() && SameEncoderInput(it->second.first, s)) return it->second.second;
  }
  EncodedVnymr e = EncodeVnymrAndSample(s);
  if (keep) (*keep)[line] = {s, e};
  return e;
}

}  // namespace navfuse
