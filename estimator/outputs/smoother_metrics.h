// The smoother's part of summary.json: its metrics next to the baseline's (heading against the
// GPS course and against the rear axle's course, the end-to-start vector against GPS's, the
// GPS-outage drift, the lateral bias, the antenna arm, the field residual) and its "solver" object.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "estimator/classical/baseline.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// baseline, outage: null where the job has none. min_course_speed_m_s: the filter's, so that
// the smoother's heading is held against the same fixes; outage_options: as requested.
nlohmann::json SmootherMetrics(const SmootherResult& r, const BaselineResult* baseline,
                               const OutageResult* outage, double min_course_speed_m_s,
                               const OutageOptions& outage_options);

// cal_source: the calibration prior, or what the baseline used when there was none.
nlohmann::json SmootherSolverJson(const SmootherResult& r, const SmootherOptions& o,
                                  const std::string& cal_source);

}  // namespace navfuse
