// libFuzzer target: one line of text through the sentence parser and the encoders.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/sentences.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  navfuse::SentenceResult r = navfuse::ParseSentence(text);
  if (r) {
    if (auto* v = std::get_if<navfuse::VnymrSentence>(&*r.sentence)) {
      // Whatever parses must encode again into something that parses.
      navfuse::ImuSample s = v->sample;
      if (s.mag_gauss.allFinite() && s.mag_gauss.cwiseAbs().maxCoeff() < 1e3 &&
          s.accel_m_s2.cwiseAbs().maxCoeff() < 1e3 && s.gyro_rad_s.cwiseAbs().maxCoeff() < 1e3 &&
          std::fabs(s.yaw_rad) < 1e3) {
        if (!navfuse::ParseSentence(navfuse::EncodeVnymr(s))) __builtin_trap();
      }
    }
  }
  return 0;
}
