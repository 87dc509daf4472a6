#include "drivers/repeated_lines.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace navfuse {
namespace {

// Sentence type (without talker), fix time and position of a GGA or RMC line that holds a fix;
// "" for any other line (no-fix sentences are each counted as such; VTG has no fix time).
std::string FixKey(std::string_view text) {
  const size_t dollar = text.find('$');
  if (dollar == std::string_view::npos || text.size() < dollar + 6) return "";
  const std::string_view type = text.substr(dollar + 3, 3);
  const bool gga = type == "GGA";
  if (!gga && type != "RMC") return "";
  std::string_view f[8];  // the address and the first seven fields
  size_t n = 0, start = dollar;
  for (size_t i = dollar; i <= text.size() && n < 8; ++i) {
    if (i < text.size() && text[i] != ',' && text[i] != '*') continue;
    f[n++] = text.substr(start, i - start);
    start = i + 1;
    if (i == text.size() || text[i] == '*') break;
  }
  if (n < 8) return "";
  // GGA: time, lat, N/S, lon, E/W, quality; RMC: time, status, lat, N/S, lon, E/W.
  const std::string_view time = f[1], status = gga ? f[6] : f[2];
  const std::string_view* position = gga ? &f[2] : &f[3];
  const bool fix = gga ? !status.empty() && status != "0" : status == "A";
  if (!fix || time.empty() || position[0].empty() || position[2].empty()) return "";
  std::string key(type);
  for (std::string_view part : {time, position[0], position[1], position[2], position[3]}) {
    key += ',';
    key += part;
  }
  return key;
}

}  // namespace

size_t DropRepeatedGpsLines(Drive* d) {
  struct Kept {
    int64_t t_ns;
    std::string key;
  };
  const int64_t window_ns = static_cast<int64_t>(kRepeatedFixWindowS * 1e9);
  std::vector<Kept> recent;         // GPS fix lines kept within the window
  std::vector<size_t> kept_before;  // kept lines before each old index
  kept_before.reserve(d->lines.size() + 1);
  size_t out = 0;
  for (size_t i = 0; i < d->lines.size(); ++i) {
    kept_before.push_back(out);
    LogLine& line = d->lines[i];
    bool repeated = false;
    if (line.stream == Stream::kGps) {
      std::string key = FixKey(line.text);
      if (!key.empty()) {
        recent.erase(std::remove_if(recent.begin(), recent.end(),
                                    [&](const Kept& k) {
                                      return std::llabs(line.t_ns - k.t_ns) >= window_ns;
                                    }),
                     recent.end());
        for (const Kept& k : recent) repeated = repeated || k.key == key;
        if (!repeated) recent.push_back({line.t_ns, std::move(key)});
      }
    }
    if (repeated) continue;
    if (out != i) d->lines[out] = std::move(line);
    ++out;
  }
  kept_before.push_back(out);
  const size_t removed = d->lines.size() - out;
  d->lines.resize(out);
  if (removed > 0)
    for (auto& c : d->comments) c.first = kept_before[std::min(c.first, kept_before.size() - 1)];
  return removed;
}

}  // namespace navfuse
