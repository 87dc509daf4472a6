// Which samples of a time series a file keeps when it is written at a lower rate than the
// sensor's: exact samples, never averages, so every row written is a row of the full series.
#pragma once

#include <cstddef>
#include <vector>

namespace navfuse {

// Rows of the sorted time axis t_s (s) to write every interval_s: for each tick
// t_s.front() + j * interval_s the sample nearest to it (the earlier one on a tie; no row
// for a tick in a gap), and always the first and the last sample. Every row when
// interval_s <= 0. Increasing indices.
std::vector<size_t> DecimatedRows(const std::vector<double>& t_s, double interval_s);

}  // namespace navfuse
