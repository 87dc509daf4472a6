// The side-by-side comparison of every estimator on one drive: summary.json
// "metrics.comparison" ({"columns": [{key, label}], "rows": [{key, label, values}]}), built from
// the metrics the jobs wrote, and the same table as terminal text and as a report table.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "estimator/outputs/report.h"

namespace navfuse {

// From summary.json metrics: heading RMS and offset per estimator, the GPS-outage drift, the
// return-to-start error and the dead reckoning's drift. Rows without a number are left out.
nlohmann::json ComparisonJson(const nlohmann::json& metrics);
// Fixed-width text, one column per estimator with at least one number ("-" where none).
std::string ComparisonText(const nlohmann::json& comparison);
// The same as a report table (id "comparison").
ReportTable ComparisonTable(const nlohmann::json& comparison);

}  // namespace navfuse
