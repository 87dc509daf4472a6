// trajectory.csv (DESIGN.md): a header row, then one row per epoch with at least
//   time_s,lat_deg,lon_deg,east_m,north_m,heading_deg,speed_m_s
// and any further named columns (sigma, biases, yaw rate) after them.
#pragma once

#include <string>
#include <vector>

#include "drivers/status.h"

namespace navfuse {

struct TrajectoryRow {
  double time_s = 0;  // receive-time axis, Unix seconds
  double lat_deg = 0, lon_deg = 0;
  double east_m = 0, north_m = 0;
  double heading_deg = 0;  // clockwise from true north, in [0, 360)
  double speed_m_s = 0;
  std::vector<double> extra;  // values of Trajectory::extra_columns, in order
};

struct Trajectory {
  std::vector<std::string> extra_columns;
  std::vector<TrajectoryRow> rows;
};

Status WriteTrajectoryCsv(const Trajectory& t, const std::string& path);
Status ReadTrajectoryCsv(const std::string& path, Trajectory* t);

}  // namespace navfuse
