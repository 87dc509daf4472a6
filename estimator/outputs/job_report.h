// report.html for a job: overview (the recording, the calibration the baseline used, the
// comparison table), the estimates with 1σ, the standard figures by section, every metric,
// the data flags and the notes, and the options.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "estimator/outputs/job_results.h"
#include "estimator/outputs/report.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// The request as the report shows it.
struct ReportRequest {
  std::string command;               // "calibrate", "filter", "smooth", "compare"
  std::string first_input;           // the first recording as given (names the title)
  std::string command_line;          // the subtitle; empty: the command
  SmootherOptions smoother_options;  // the note on what s_a is depends on them
};

// summary: what summary.json holds (inputs, metrics, flags, notes, options); comparison:
// metrics.comparison, or null for no comparison table.
Report BuildJobReport(const ReportRequest& request, const JobResults& r,
                      const nlohmann::json& summary, const nlohmann::json* comparison);

}  // namespace navfuse
