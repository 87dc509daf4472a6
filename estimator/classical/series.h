// Operations on the baseline's uniform series: moving averages, angle interpolation, circular
// means, runs of a flag and per-stop means. Used by the classical library's files only.
#pragma once

#include <cstddef>
#include <vector>

#include "estimator/common/numeric.h"

namespace navfuse {

// Centred moving average over 2*half+1 samples (NaN samples skipped).
std::vector<double> MovingAverage(const std::vector<double>& x, size_t half);
// Centred moving standard deviation over 2*half+1 samples.
std::vector<double> MovingStd(const std::vector<double>& x, size_t half);
// Index of the last t_s[i] <= t (or 0).
size_t Bracket(const std::vector<double>& t_s, double t);
// Angle a at t, interpolated along the shorter arc; NaN outside [t_s.front(), t_s.back()] or
// next to a NaN sample.
double InterpAngle(const std::vector<double>& t_s, const std::vector<double>& a, double t);
// Circular mean of angles (NaN skipped); NaN when none is left.
double CircularMean(const std::vector<double>& a);

// Per-stop means of x (the stops' edges left out), interpolated linearly in time between stop
// midpoints, held outside; 0 everywhere when no stop has a finite sample.
std::vector<double> StopInterpolated(const std::vector<double>& t, const std::vector<double>& x,
                                     const std::vector<Run>& stops);

}  // namespace navfuse
