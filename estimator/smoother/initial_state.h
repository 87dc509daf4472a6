// Initial values: every parameter block's value before the first solve, from the fixes, the
// gyro and the classical pipeline's values (SmootherInitialValues) where the job gives them.
#pragma once

#include <string>
#include <vector>

#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// The classical initial values: GPS-interpolated position and speed, the baseline's
// complementary-filter heading (else the de-biased gyro's) aligned to GPS course with a slowly
// varying offset, the baseline's gyro bias and x_c, magnetometer calibration by linear least
// squares of the field against that heading. prior and base may be null.
void InitialState(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                  const SmootherInitialValues* base, State* s, std::vector<std::string>* notes);

}  // namespace smoother
}  // namespace navfuse
