#include "estimator/outputs/report_flags.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "drivers/format.h"
#include "drivers/samples.h"
#include "estimator/outputs/summary.h"

namespace navfuse {
namespace {

// A kind's count for the summary line: "gps_jump ×4 (in 3 spans)".
std::string KindCount(const std::string& kind, size_t flags, size_t spans) {
  std::string s = kind + " ×" + std::to_string(flags);
  if (spans > 1 && spans < flags) s += " (in " + std::to_string(spans) + " spans)";
  return s;
}

}  // namespace

std::vector<FlagSpan> MergeFlags(const nlohmann::json& flags, double merge_gap_s) {
  std::vector<FlagSpan> spans;
  std::map<std::string, size_t> open;  // kind -> index of its latest span
  for (const auto& f : flags) {
    const std::string kind = f.value("kind", "");
    const double t0 = NumberAt(f, "t_begin_s"), t1 = std::max(NumberAt(f, "t_end_s"), t0);
    const auto it = open.find(kind);
    if (it != open.end()) {
      FlagSpan& s = spans[it->second];
      const bool timed = std::isfinite(t0) && std::isfinite(s.t_end_s);
      if (timed && t0 <= s.t_end_s + merge_gap_s && t1 >= s.t_begin_s - merge_gap_s) {
        s.t_begin_s = std::min(s.t_begin_s, t0);
        s.t_end_s = std::max(s.t_end_s, t1);
        ++s.count;
        continue;
      }
    }
    spans.push_back({kind, t0, std::isfinite(t1) ? t1 : t0, 1, f.value("detail", "")});
    open[kind] = spans.size() - 1;
  }
  for (FlagSpan& s : spans)
    if (s.count > 1) s.detail += Printf(" (and %zu more like it in this span)", s.count - 1);
  return spans;
}

std::string FlagsSummary(const nlohmann::json& flags, const std::vector<FlagSpan>& spans) {
  std::vector<std::string> kinds;
  std::map<std::string, std::pair<size_t, size_t>> n;  // kind -> flags, spans
  for (const FlagSpan& s : spans) {
    if (!n.count(s.kind)) kinds.push_back(s.kind);
    n[s.kind].first += s.count;
    n[s.kind].second += 1;
  }
  std::string text =
      std::to_string(flags.size()) + (flags.size() == 1 ? " data flag" : " data flags");
  for (size_t i = 0; i < kinds.size(); ++i)
    text += (i ? ", " : ": ") + KindCount(kinds[i], n[kinds[i]].first, n[kinds[i]].second);
  return text;
}

ReportSection FlagsSection(const nlohmann::json& flags, double t0_s) {
  ReportSection fl{"flags", "Data flags", {}};
  fl.items.push_back(
      ReportText{"What data screening found before the estimators ran, and what was done about "
                 "it. Flags of one kind less than 30 s apart are one span here (summary.json "
                 "flags has each); the spans are shaded red on the time plots."});
  const std::vector<FlagSpan> spans = MergeFlags(flags, 30.0);
  ReportDetails d;
  d.id = "flags-details";
  d.summary = FlagsSummary(flags, spans) + " (open for the table)";
  ReportTable t;
  t.id = "flags-table";
  t.header = {"kind", "from (s)", "to (s)", "flags", "what"};
  auto rel = [&](double v) { return std::isfinite(v) ? Printf("%.1f", v - t0_s) : std::string(); };
  for (const FlagSpan& s : spans)
    t.rows.push_back({s.kind, rel(s.t_begin_s), rel(s.t_end_s), std::to_string(s.count), s.detail});
  d.tables.push_back(std::move(t));
  fl.items.push_back(std::move(d));
  return fl;
}

}  // namespace navfuse
