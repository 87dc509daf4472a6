// The classical baseline (DESIGN.md "The complementary filter baseline"): tilt-compensated
// magnetometer heading (raw and calibrated), gyro heading, complementary filter, forward
// velocity from accel with the seed's adjustments, GPS speed and course, dead reckoning, the
// lateral check a_y vs omega*V and x_c by least squares; with the metrics against GPS.
//
// Frames: heading clockwise from true north; body x forward, y right, z down; gyro z > 0 is a
// right turn; magnetic heading = atan2(-h_y, h_x) of the tilt-compensated corrected field, and
// true heading = magnetic heading + D.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/calibration.h"
#include "estimator/common/local_frame.h"
#include "estimator/common/numeric.h"
#include "estimator/common/trajectory.h"

namespace navfuse {

struct FilterOptions {
  double sample_rate_hz = 0.0;  // uniform rate the IMU is resampled to; 0: its median rate, Hz
  // Complementary-filter crossover, Hz (tau = 1 / (2 pi f) = 1060 s): where the de-biased gyro's
  // drift over tau balances the calibrated magnetometer's error averaged over tau
  // (docs/decisions.md).
  double crossover_hz = 0.00015;
  // Level the magnetometer (and the gyro's yaw rate) with the IMU's roll/pitch shifted to the
  // gyro's (EstimateTiltCorrection in mag_calibration.h), as calibrate does.
  bool level_from_gyro = true;
  double heading_offset_deg = kNaN;         // D (magnetic = true - D); NaN: from GPS course, else 0
  double min_course_speed_m_s = 4.0;        // GPS course used for metrics and D above this speed
  double offset_max_yaw_rate_rad_s = 0.05;  // D only from fixes turning slower than this, rad/s
  // Stationary detection: all of these over a window.
  double stationary_window_s = 1.0;  // window, s
  // Gyro bounds sit between idle and a crawl through a parking lot, which would otherwise pass
  // for a bias.
  double stationary_gyro_rad_s = 0.006;     // |mean gyro z| below, rad/s
  double stationary_gyro_std_rad_s = 0.01;  // std of gyro z below, rad/s
  double stationary_accel_std_m_s2 = 0.25;  // std of accel x below (idle vibration), m/s^2
  double stationary_gps_speed_m_s = 0.5;    // GPS speed below (where GPS covers), m/s
  // Where GPS is slower than this and the gyro still, the IMU's own accel-x std there may
  // raise the stationary bound (IMUs that shake more at idle than on the road), m/s.
  double idle_gps_speed_m_s = 0.2;
  double min_stationary_s = 2.0;           // shorter still stretches are not stops, s
  double min_bias_stop_s = 3.0;            // stops used for the gyro/accel biases, s
  bool remove_drift_between_stops = true;  // ramp so speed returns to zero at the next stop
  bool clamp_negative_speed = true;        // a car in a drive does not reverse
  bool tilt_compensated_rate = true;       // heading rate from gyro y, z and roll/pitch
  double lateral_smoothing_s = 1.0;        // moving average on a_y, gyro z for the lateral check, s
  double x_c_min_yaw_accel_rad_s2 = 0.05;  // |omega_dot| above this for the ratio-mean x_c
  double max_gps_gap_s = 2.5;       // differenced-fix speed/course only across gaps below this, s
  double dr_start_speed_m_s = 1.0;  // dead reckoning starts where GPS first exceeds this, m/s
  double lateral_min_speed_m_s = 2.0;  // lateral check and x_c from GPS speeds above this, m/s
};

// Per-epoch series on the uniform grid.
struct BaselineSeries {
  std::vector<double> t_s;
  std::vector<double> roll_rad, pitch_rad;
  std::vector<double> gyro_z_rad_s, accel_x_m_s2, accel_y_m_s2;
  std::vector<double> mag_heading_raw_rad;  // magnetic, uncalibrated (+ D)
  std::vector<double> mag_heading_cal_rad;  // magnetic, calibrated (+ D)
  std::vector<double> mag_field_cal_gauss;  // corrected horizontal field strength
  std::vector<double> gyro_heading_rad;     // de-biased gyro integrated, started at the filter's
  std::vector<double> filter_heading_rad;   // complementary filter, true heading
  std::vector<double> vn_yaw_rad;           // the VN-100's own yaw (NaN where absent)
  std::vector<double> gyro_bias_rad_s;      // interpolated between stops
  std::vector<double> accel_bias_m_s2;      // interpolated between stops
  std::vector<int> stationary;              // 1 while stopped
  std::vector<double> speed_accel_m_s;      // accel x integrated with the adjustments
  std::vector<double> speed_gps_m_s;        // GPS speed interpolated (NaN outside GPS)
  std::vector<double> yaw_accel_rad_s2;     // d(omega)/dt of the smoothed gyro, rad/s^2
  std::vector<double> omega_v_m_s2;         // smoothed omega * GPS speed
  std::vector<double> accel_y_smooth_m_s2;
  std::vector<double> dr_east_m, dr_north_m;          // dead reckoning, accel speed
  std::vector<double> dr_gps_east_m, dr_gps_north_m;  // dead reckoning, GPS speed
};

// GPS fixes in the local frame with speed and course.
struct GpsSeries {
  std::vector<double> t_s, east_m, north_m, lat_deg, lon_deg;
  std::vector<double> speed_m_s;   // RMC where present, else differenced fixes
  std::vector<double> course_rad;  // NaN where unknown
  std::vector<int> from_rmc;       // 1: speed/course from RMC/VTG
};

struct HeadingError {
  size_t count = 0;          // GPS fixes compared
  double rms_deg = kNaN;     // after the constant offset is removed
  double offset_deg = kNaN;  // mean of (estimate - course)
  double max_abs_deg = kNaN;
};

// Position error of a dead-reckoned track against GPS.
struct DeadReckoningError {
  double start_s = kNaN;  // when it was aligned to GPS
  double at_60_s_m = kNaN, at_120_s_m = kNaN, at_end_m = kNaN;
  double rms_first_60_s_m = kNaN;
  double distance_m = kNaN;  // GPS path length start to end
  double end_percent_of_distance = kNaN;
};

struct LateralCheck {
  size_t count = 0;                // moving samples used
  double correlation = kNaN;       // a_y vs omega*V
  double gain = kNaN;              // least-squares slope of a_y on omega*V
  double x_c_m = kNaN;             // a_y - omega V = x_c omega_dot + c, least squares, whole drive
  double x_c_sigma_m = kNaN;       // from the normal matrix on 1 s means (see baseline.cc)
  double x_c_ratio_mean_m = kNaN;  // the seed's variant: mean of (a_y - omega V)/omega_dot
  size_t ratio_count = 0;
};

struct BaselineResult {
  BaselineSeries series;
  GpsSeries gps;
  bool has_gps = false;
  LocalFrame frame{0.0, 0.0};
  Calibration calibration;  // mag calibration used + D, biases, x_c
  Calibration sigma;
  std::string heading_offset_source;
  size_t stops = 0;
  double sample_rate_hz = 0;
  std::map<std::string, HeadingError> heading_errors;  // raw_mag, calibrated_mag, gyro, ...
  DeadReckoningError dr_accel, dr_gps_speed;
  LateralCheck lateral;
  double velocity_rms_vs_gps_m_s = kNaN;
  // Correlation of GPS course changes with gyro heading changes over 2 s while moving: about +1
  // for a sound recording, about -1 for a mirrored GPS track.
  double course_turn_correlation = kNaN;
  std::vector<std::string> notes;
};

// Magnetic heading of one reading: corrected = S (m - b), tilt-compensated with roll, pitch.
double MagneticHeading(const Eigen::Vector3d& mag_gauss, double roll_rad, double pitch_rad,
                       const Calibration& cal, double* horizontal_gauss = nullptr);
// The complementary filter on a uniform or non-uniform grid: heading_k = heading_{k-1} +
// rate_k dt + K wrap(mag_k - prediction), K = dt / (tau + dt), tau = 1 / (2 pi crossover).
// Started at the circular mean of the first tau of (mag - integrated rate).
std::vector<double> ComplementaryFilter(const std::vector<double>& t_s,
                                        const std::vector<double>& rate_rad_s,
                                        const std::vector<double>& mag_heading_rad,
                                        double crossover_hz);
// GPS speed and course: RMC where present, else central differences of the ENU fixes.
GpsSeries MakeGpsSeries(const std::vector<GpsFix>& fixes, const LocalFrame& frame,
                        double max_gap_s);
// The baseline's heading estimates, by the names BaselineResult::heading_errors uses
// (vn100_yaw only where the recording has the VN-100's yaw).
std::vector<std::pair<std::string, const std::vector<double>*>> HeadingEstimates(
    const BaselineSeries& s);
// Heading error against GPS course at fixes faster than min_speed, one constant offset
// removed. heading is sampled at t_s (interpolated with wrap).
HeadingError HeadingErrorAgainstCourse(const std::vector<double>& t_s,
                                       const std::vector<double>& heading_rad, const GpsSeries& gps,
                                       double min_speed_m_s);
// Where the GPS course says the rear axle pointed: a fix received at t was taken at
// t - time_offset_s on the IMU clock, and an antenna antenna_x_m ahead of the axle moves
// atan(omega x_a / V) off the car's heading in a turn at yaw rate omega (rate_rad_s at
// rate_t_s, interpolated).
struct AxleCourse {
  double time_offset_s = 0.0;
  double antenna_x_m = 0.0;
  std::vector<double> rate_t_s, rate_rad_s;
};
// HeadingErrorAgainstCourse against that course: the fix at t - time_offset_s, its course
// less the antenna's lead. With the smoother's offset, arm and yaw rate it leaves what no
// heading estimate could remove (the car's, not the antenna's).
HeadingError HeadingErrorAgainstAxleCourse(const std::vector<double>& t_s,
                                           const std::vector<double>& heading_rad,
                                           const GpsSeries& gps, double min_speed_m_s,
                                           const AxleCourse& axle);
// Error of a track (t, east, north) against the GPS fixes, from start_s on.
DeadReckoningError DeadReckoningErrorAgainstGps(const std::vector<double>& t_s,
                                                const std::vector<double>& east_m,
                                                const std::vector<double>& north_m,
                                                const GpsSeries& gps, double start_s);
// |(p(t1) - p(t0)) - (g1 - g0)|, m: a track's end-to-start vector against GPS's over the same
// span, t0 and t1 the first and last fixes g0, g1 at which the track (t on GPS's clock, east,
// north) has a position. NaN with fewer than two such fixes. Where GPS does not end where it
// started, a track that does is wrong by GPS's own end-to-start distance, not right.
double EndToStartErrorAgainstGps(const std::vector<double>& t_s, const std::vector<double>& east_m,
                                 const std::vector<double>& north_m, const GpsSeries& gps);
// Distance from GPS's last fix to its first, m (NaN without fixes).
double GpsEndToStartDistance(const GpsSeries& gps);

// Runs the whole baseline on a drive. mag_cal: hard/soft iron to apply (identity if none).
Status RunBaseline(const Drive& drive, const Calibration& mag_cal, const FilterOptions& options,
                   BaselineResult* result);

// trajectory.csv rows: filter heading, dead-reckoned track (accel speed), with the other
// headings, speeds and biases as extra columns. One row per IMU epoch, or with interval_s > 0
// the epochs DecimatedRows keeps (estimator/common/decimation.h).
Trajectory BaselineTrajectory(const BaselineResult& r, double interval_s = 0);
// Writes trajectory.csv, headings.csv, velocity.csv, lateral.csv (the IMU epochs, as
// BaselineTrajectory keeps them for interval_s) and gps.csv (every fix) into dir.
Status WriteBaselineCsvs(const BaselineResult& r, const std::string& dir, double interval_s);

}  // namespace navfuse
