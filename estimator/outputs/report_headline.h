// The report's first lines, in words: how good the magnetometer calibration is, which heading
// estimate is best and by how much against the filter's and the VN-100's, how far the smoother
// and dead reckoning drift without GPS, and what the recording held.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimator/outputs/job_results.h"

namespace navfuse {

// The column key of a comparison row's best value: the row's "best" where summary.json gives
// one, else the smallest magnitude among at least two values; "" when the row has no such.
std::string BestColumn(const nlohmann::json& row);

// summary: what summary.json holds; comparison: metrics.comparison or null.
std::vector<std::string> ReportHeadline(const JobResults& r, const nlohmann::json& summary,
                                        const nlohmann::json* comparison);

}  // namespace navfuse
