// Keyword arguments -> a JobRequest: the option names summary.json "options" prints, in its
// groups (smoother={...}, filter={...}, calibration_options={...}, outputs={...}) or flat where
// the name belongs to one group of the command; an unknown name raises TypeError naming it.
#pragma once

#include "estimator/jobs/pipeline.h"
#include "python/py_common.h"

namespace navfuse::python {

// command: "calibrate", "filter", "smooth", "compare". calibration: None, a path to a
// calibration.json/.yaml or summary.json, a Result, or a dict like summary.json "calibration".
JobRequest MakeRequest(const std::string& command, const py::object& calibration,
                       const py::object& outage, const py::kwargs& options);

// The request without its progress callback, as JSON (a Result's pickle), and back.
nlohmann::json RequestToJson(const JobRequest& r);
JobRequest RequestFromJson(const nlohmann::json& j);

}  // namespace navfuse::python
