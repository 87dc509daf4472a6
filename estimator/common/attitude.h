// Attitude of an IMU sample: levelling rotation, roll/pitch (the VN-100's or the specific
// force's), and the constant roll/pitch shift that brings the IMU's attitude to the gyro's.
// And the direction of the Earth's field from a dipole model. Shared by the classical
// calibration and filter and by the smoother.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

// A constant shift of the IMU's roll/pitch (EstimateTiltCorrection), rad.
struct TiltCorrection {
  bool applied = false;
  double roll_rad = 0, pitch_rad = 0;  // added to the IMU's roll/pitch
  double sigma_roll_rad = kNaN, sigma_pitch_rad = kNaN;
  std::string note;
};

// Levelling rotation: v_level = R(roll, pitch) v_body = Ry(pitch) Rx(roll) v_body.
Eigen::Matrix3d LevelRotation(double roll_rad, double pitch_rad);
// Roll and pitch of a sample: the VN-100's where present, else from the specific force.
void SampleTilt(const ImuSample& s, double* roll_rad, double* pitch_rad);
// The same, shifted by a tilt correction where it was applied.
void SampleTilt(const ImuSample& s, const TiltCorrection& c, double* roll_rad, double* pitch_rad);
// The constant shift that brings the IMU's roll/pitch to the gyro: over one-second windows, the
// x/y rates the gyro measures less those the attitude's Euler kinematics give (its roll/pitch
// change, and the yaw rate through its tilt) are regressed on what a tilt shift would change,
// with the gyro biases as intercepts. The VN-100 levels with its accelerometer, whose x/y bias
// tilts it (0.29 deg of pitch for 0.05 m/s^2); the gyro knows the true vertical from every turn.
// Measured on ../shared/datasets: pitch -0.38..-0.56 deg on the drives, -0.27..-0.55 on the
// circles runs, roll within 0.15 deg. Not applied (zero, with the reason
// in note) with fewer than 60 windows, a standard error above 0.15 deg (turns of one rate only,
// as a recording that is all circles) or a shift beyond 3 deg.
// pitch_accel_time_s > 0: the IMU's pitch error is taken as a constant plus gains times its
// forward acceleration (accel x less the pitch's gravity) and the yaw rate squared (the
// centripetal part of accel x), both low-passed over that time, s, and the shift is the
// constant's: the VN-100's pitch follows the acceleration (BENCHMARKS.md, "The VN-100's pitch
// under acceleration"), and as cars brake into turns its error in turns, where the regression
// looks, is not its mean over the drive (0.11 deg off on the simulated 40-minute town drives).
// The roll is fitted as with 0: a constant error.
TiltCorrection EstimateTiltCorrection(const std::vector<ImuSample>& imu,
                                      double pitch_accel_time_s = 0.0);

// Magnetic dip of a centred dipole field (pole at 80.7 N, 72.7 W, epoch 2020): tan I = 2 tan
// of the geomagnetic latitude. Good to a few degrees in mid-latitudes.
double DipoleInclinationDeg(double lat_deg, double lon_deg);

// The same centred dipole's field strength, gauss: B0 sqrt(1 + 3 sin^2 of the geomagnetic
// latitude) in total, B0 cos(geomagnetic latitude) horizontally, B0 = 0.298 G (IGRF 2020
// g10, g11, h11). The real field departs from it by up to about 15% in mid-latitudes (the
// non-dipole part; more over the South Atlantic).
struct DipoleField {
  double inclination_deg = 0;
  double horizontal_gauss = 0;
  double total_gauss = 0;
};
DipoleField DipoleFieldAt(double lat_deg, double lon_deg);

}  // namespace navfuse
