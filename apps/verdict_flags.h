// The calibration verdict's thresholds as command-line options (calibrate, smooth, compare),
// each help text with its unit and reason.
#pragma once

#include <CLI/CLI.hpp>

#include "estimator/classical/calibration_verdict.h"

namespace navfuse::apps {

void AddVerdictOptions(CLI::App* sub, VerdictOptions* o);

}  // namespace navfuse::apps
