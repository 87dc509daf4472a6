// The report's plain series (ReportData, for BuildStandardFigures) from what a job computed:
// the magnetometer raw and corrected, every heading, speed, lateral acceleration and x_c, the
// tracks in one local frame, the smoother's field residual, and the spans to shade.
#pragma once

#include <nlohmann/json.hpp>

#include "estimator/outputs/job_results.h"
#include "estimator/outputs/report.h"

namespace navfuse {

// flags: summary.json "flags" ([{kind, t_begin_s, t_end_s, ...}]); their spans are shaded.
// Heading errors are taken at the GPS fixes at least min_course_speed_m_s fast (the filter's
// option of that name).
ReportData MakeReportData(const JobResults& r, const nlohmann::json& flags,
                          double min_course_speed_m_s);

}  // namespace navfuse
