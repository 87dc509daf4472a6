// Data screening, run before the estimators (issue 8): finds the spans of a drive that a sensor
// or a logger got wrong, says what and where (flags for summary.json and the report), and hands
// on a cleaned drive:
//   gps_jump         fixes off the track that the neighbouring fixes and the gyro predict
//                    (removed from the cleaned drive)
//   gps_frozen       the same position repeated while the IMU says the car moves (repeats
//                    removed; the first of them is kept, it was true when it was taken)
//   gps_dropout      no fix for longer than gps_dropout_min_s
//   imu_gap          no IMU sample for longer than imu_gap_min_s (left as it is: bridging
//                    it with invented samples helped as often as it hurt)
//   time_backwards   the receive clock stepped back (seen in a drive log's arrival order);
//                    later lines are shifted forward by the step and the samples rebuilt
//   out_of_order     receive times a little out of order (re-ordered by the reader)
//   duplicate_time   IMU samples sharing one receive time (repeats removed)
//   mag_disturbance  |B| away from the local field (magnetometer set to NaN there, which every
//                    estimator skips)
//   no_circles       no calibration circles (information: calibrate needs them)
//   no_gps           no fix at all
//   never_moves      the car stands still for the whole recording
// Times are Unix s on the drive's receive-time axis.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"

namespace navfuse {

struct ScreeningOptions {
  // --- GPS jumps: each fix is predicted from the two accepted fixes before it (velocity
  // turned by the gyro's heading change) in a forward and a backward pass; a fix both passes
  // reject is a jump.
  double gps_jump_gate_m = 15.0;           // prediction error allowed one second out, m
  double gps_jump_gate_growth_m_s2 = 1.5;  // gate grows by this times the horizon squared, m/s^2
  double gps_jump_reset_s = 15.0;          // a pass starts afresh after this long without, s
  // --- frozen GPS: a run of identical positions is frozen when the IMU says moving and, where
  // the next fix follows soon, that fix is far from the run (the car moved meanwhile): a puck
  // pinning its position while stopped is not frozen (docs/decisions.md).
  double gps_frozen_min_s = 3.0;               // shortest run flagged, s
  double gps_frozen_moving_fraction = 0.3;     // IMU moving at least this fraction of the run
  double gps_frozen_release_max_s = 3.0;       // next fix within this of the run: check it, s
  double gps_frozen_release_m = 15.0;          // next fix at least this far from the run, m
  double gps_frozen_min_speed_m_s = 1.0;       // and that distance over the run's length above, m/s
  double gps_frozen_reported_speed_m_s = 2.0;  // or the run's median reported speed above, m/s
  // --- gaps
  double gps_dropout_min_s = 10.0;  // s
  double imu_gap_min_s = 1.0;       // s (and at least 10 median intervals)
  // --- receive clock
  double clock_jump_min_s = 0.5;  // a step back at least this long is a clock jump, s
  // --- magnetometer: |m - b| (b from a sphere fit of the whole drive) against its 60 s
  // running median
  double mag_disturbance_min_gauss = 0.1;  // deviation flagged, gauss
  double mag_median_window_s = 60.0;       // s
  double mag_bin_s = 0.5;                  // bins whose medians the running median takes, s
  double mag_min_s = 0.5;                  // shorter excursions are noise, s
  double mag_pad_s = 1.0;                  // span widened by this on each side, s
  // --- motion (IMU): moving when, over a 1 s window, any of these is exceeded
  double moving_gyro_rad_s = 0.02;       // |mean gyro z|, rad/s
  double moving_gyro_std_rad_s = 0.01;   // std of gyro z, rad/s
  double moving_accel_std_m_s2 = 0.25;   // std of accel x, m/s^2
  double never_moves_fraction = 0.02;    // moving less than this fraction of the drive, and
  double never_moves_gps_extent_m = 25;  // GPS within this of its median (where there is GPS)
  bool check_circles = true;             // flag no_circles (calibrate needs circles)
};

struct DataFlag {
  std::string kind;  // see the table above
  double t_begin_s = 0, t_end_s = 0;
  std::string detail;  // one line: what was seen and what was done about it
};

struct ScreenedDrive {
  Drive drive;  // cleaned; its lines only where the receive clock was repaired (the estimators
                // read the samples and fixes; copying an hour's lines is most of screening)
  std::vector<DataFlag> flags;
};

// Screens in; out->drive is the cleaned copy. An error only when there are no IMU samples.
Status ScreenDrive(const Drive& in, const ScreeningOptions& options, ScreenedDrive* out);

// [{"kind": ..., "t_begin_s": ..., "t_end_s": ..., "detail": ...}, ...]
nlohmann::json FlagsToJson(const std::vector<DataFlag>& flags);

}  // namespace navfuse
