// The report's data flags: summary.json "flags" merged into spans (one row per kind and stretch
// of drive, however many flags fell in it), under a one-line summary that is all a reader sees
// until they open the table.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimator/outputs/report.h"

namespace navfuse {

struct FlagSpan {
  std::string kind;
  double t_begin_s = 0, t_end_s = 0;  // NaN where the flag holds no time
  size_t count = 0;                   // flags merged into it
  std::string detail;                 // the first flag's, with "(and N more)"
};

// Flags of one kind whose spans lie within merge_gap_s of each other become one span; spans
// keep the order of their first flag's time.
std::vector<FlagSpan> MergeFlags(const nlohmann::json& flags, double merge_gap_s);

// "6 data flags: gps_jump ×4 (in 3 spans), mag_disturbance ×1, gps_dropout ×1".
std::string FlagsSummary(const nlohmann::json& flags, const std::vector<FlagSpan>& spans);

// The section: a sentence on what flags are, the summary line opening the merged table; times
// in seconds from t0_s.
ReportSection FlagsSection(const nlohmann::json& flags, double t0_s);

}  // namespace navfuse
