// What `navfuse info` says about a drive: counts, rates, duration, time span, gaps, rejects by
// reason, units found — as text for a person and as JSON for scripts and tests.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "drivers/drive.h"

namespace navfuse {

struct InfoOptions {
  double gap_threshold_s = 0.5;  // report receive-time gaps longer than this (s)
  size_t max_examples = 3;       // rejected lines shown per reason
};

nlohmann::json DriveInfoJson(const Drive& d, const InfoOptions& o = {});
std::string DriveInfoText(const Drive& d, const InfoOptions& o = {});

}  // namespace navfuse
