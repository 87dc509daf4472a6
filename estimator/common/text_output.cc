#include "estimator/common/text_output.h"

#include <charconv>
#include <cstdio>
#include <system_error>

namespace navfuse {
namespace {

// Room for any double in fixed notation with up to 40 decimals (1e308 has 309 digits).
constexpr int kBufferChars = 360;

// What printf writes for a format with one double, when to_chars cannot (a longer field).
void AppendPrintf(std::string* out, const char* format, int precision, double v) {
  const int n = std::snprintf(nullptr, 0, format, precision, v);
  if (n <= 0) return;
  const size_t at = out->size();
  out->resize(at + n + 1);
  std::snprintf(&(*out)[at], n + 1, format, precision, v);
  out->resize(at + n);
}

}  // namespace

void AppendFixed(std::string* out, double v, int decimals) {
  char buf[kBufferChars];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) return AppendPrintf(out, "%.*f", decimals, v);
  out->append(buf, r.ptr);
}

void AppendGeneral(std::string* out, double v, int digits) {
  char buf[kBufferChars];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  if (r.ec != std::errc()) return AppendPrintf(out, "%.*g", digits, v);
  out->append(buf, r.ptr);
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::Error(path + ": cannot open for writing");
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  ok = (std::fclose(f) == 0) && ok;
  return ok ? Status::Ok() : Status::Error(path + ": write failed");
}

}  // namespace navfuse
