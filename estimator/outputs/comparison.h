// The side-by-side comparison of every estimator on one drive: summary.json
// "metrics.comparison" ({"columns": [{key, label, available}], "rows": [{key, label, values,
// best}], "notes": [...]}), built from the metrics the jobs wrote, and the same table as
// terminal text and as a report table.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "estimator/outputs/report.h"

namespace navfuse {

// From summary.json metrics: heading RMS and mean offset per estimator, the GPS-outage drift,
// the end-to-start error against GPS's and the dead reckoning's drift. Rows without a number
// are left out. have_mag_calibration: circles were found or --calibration given; without one the
// "cal. mag" column holds no numbers (the baseline's calibrated heading is the raw one) and a
// note says why. Each row's "best" is the key of the column with the lowest value (the smallest
// magnitude for the signed offset), null where fewer than two columns hold a number.
nlohmann::json ComparisonJson(const nlohmann::json& metrics, bool have_mag_calibration);
// Fixed-width text, one column per estimator with at least one number ("-" where none, "—" in a
// column that is not available), the best value of each row followed by "*", then a legend and
// the notes.
std::string ComparisonText(const nlohmann::json& comparison);
// The same as a report table (id "comparison"), numbers only; the notes in its caption.
ReportTable ComparisonTable(const nlohmann::json& comparison);

}  // namespace navfuse
