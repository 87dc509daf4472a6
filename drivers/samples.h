// The two sample types every recording is reduced to. SI inside (radians, m/s, m/s^2, rad/s),
// except the magnetometer, which stays in gauss as the VN-100 reports it.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace navfuse {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kGravity = 9.80665;  // standard gravity, m/s^2 (the model's g)

// One VN-100 $VNYMR epoch. Body frame: x forward, y right, z down.
struct ImuSample {
  double t_s = kNaN;  // receive time, Unix seconds (host clock)
  // The VN-100's own AHRS attitude: yaw clockwise from (its idea of) magnetic north.
  double yaw_rad = kNaN;
  double pitch_rad = kNaN;
  double roll_rad = kNaN;
  Eigen::Vector3d mag_gauss = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Constant(kNaN);  // specific force, ~-g on z at rest
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Constant(kNaN);

  bool has_attitude() const { return std::isfinite(yaw_rad); }
};

// GGA fix quality values (NMEA 0183).
enum class FixQuality : int {
  kNoFix = 0,
  kGps = 1,
  kDgps = 2,
  kPps = 3,
  kRtk = 4,
  kFloatRtk = 5,
  kEstimated = 6,
  kManual = 7,
  kSimulation = 8,
};

// One GPS fix: a GGA, with RMC/VTG speed and course merged in where they share the fix time.
struct GpsFix {
  double t_s = kNaN;            // receive time, Unix seconds (host clock)
  double utc_s = kNaN;          // UTC time of the fix, Unix seconds (date from RMC or receive time)
  double time_of_day_s = kNaN;  // UTC seconds of day as in the sentence
  double lat_deg = kNaN;
  double lon_deg = kNaN;
  double alt_m = kNaN;  // above mean sea level (GGA field 9)
  int fix_quality = 1;  // FixQuality value; 0 never reaches Drive::gps
  int satellites = -1;  // -1: unknown
  double hdop = kNaN;
  double speed_m_s = kNaN;   // from RMC/VTG where present
  double course_deg = kNaN;  // true course over ground, clockwise from north

  bool has_speed() const { return std::isfinite(speed_m_s); }
  bool has_course() const { return std::isfinite(course_deg); }
};

}  // namespace navfuse
