// The report's first lines, in words: how good the magnetometer calibration is, which heading
// estimate is best and by how much against the filter's and the VN-100's, how far the smoother
// and dead reckoning drift without GPS, and what the recording held.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimator/outputs/job_results.h"

namespace navfuse {

// summary: what summary.json holds; comparison: metrics.comparison or null.
std::vector<std::string> ReportHeadline(const JobResults& r, const nlohmann::json& summary,
                                        const nlohmann::json* comparison);

}  // namespace navfuse
