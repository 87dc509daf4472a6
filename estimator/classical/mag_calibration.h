// Magnetometer calibration from a circles run: find the circling part, fit the lab's 2-D
// ellipse (hard iron = centre; soft iron = rotation by the tilt and scaling by short/long axis)
// and a full 3-D ellipsoid, with residuals and bootstrap uncertainties.
//
// Model: corrected = S (m_raw - b). The 2-D fit is done on the raw field levelled by the mean
// roll/pitch of the circles (a car on flat ground circles in a plane, but one IMU is pitched
// 5.7 deg, and a body-frame x/y fit would then swallow part of the vertical field into b_x),
// the IMU's roll/pitch shifted to agree with the gyro (EstimateTiltCorrection) where it can be.
// Scale gauge: the horizontal 2x2 block of S has determinant 1 (the lab's scaling, made
// area-preserving); the corrected horizontal field strength is reported as B_h. The vertical
// parts (b_z, the z row/column of S) are not observable from flat circles: S_zz = 1, no
// coupling, and b_z follows from an assumed magnetic inclination (dipole model at the GPS
// position, or the option) with its uncertainty carried into sigma.
// What level circles determine (raw = b + S^-1 field, M = S^-1): the horizontal centre
// b_xy + M_hz B_z (the coupling's share is a constant, indistinguishable from hard iron), M_hh
// up to scale, M_zh (z varying with heading; not used: it matters only when tilted, ~1e-4 G on
// 4-degree hills) and one constant b_z + M_zz B_z. Hills of a few degrees add too little to
// separate more (B_h sin 4 deg ~ 0.015 G of vertical variation times a coupling of ~0.02). A bias
// of the roll/pitch source moves the centre by B_z x bias the same way (0.008 G per degree in
// Boston): the VN-100 levels with its accelerometer, whose x/y bias tilts it (0.3 deg for
// 0.05 m/s^2), and on every recording in ../shared/datasets its pitch sits 0.3-0.6 deg above
// what the gyro says. Hence the gyro levelling. So b_xy is the level-ground centre
// (truth b plus the coupling's share), which is what heading on the road needs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/attitude.h"
#include "estimator/common/calibration.h"

namespace navfuse {

struct CalibrationOptions {
  double smoothing_s = 2.0;  // moving-average window on gyro z for detection, s
  // |smoothed gyro z| while circling, rad/s (~4.6 deg/s): well below circling rates, so that
  // a rate sagging for a few seconds does not split the circles
  double min_turn_rate_rad_s = 0.08;
  double max_dropout_s = 3.0;  // a slower stretch this long still belongs to the circles
  // A step between samples longer than this (and than 2.5 median intervals) is a gap, s: the
  // rate is not held across it. Relative to the median so that a 1 Hz IMU still integrates.
  double max_sample_step_s = 0.5;
  int min_imu_samples = 30;  // fewer in the recording: no circles to look for (30 s at 1 Hz)
  // Fewer magnetometer readings on the circles: no fit (an ellipse has 5 parameters; 24 is
  // 4 circles of 6 samples, a 1 Hz IMU on 4 quick circles).
  int min_mag_readings = 24;
  double min_turns = 0.9;          // heading sweep the data must cover, turns
  double min_field_gauss = 0.03;   // corrected horizontal field below this: not the Earth's
  double max_field_gauss = 0.8;    // above this: not the Earth's (or wrong units)
  double min_axis_ratio = 0.3;     // short/long axis below this: not a usable ellipse
  int bootstrap_samples = 200;     // moving-block bootstrap replicates for sigma
  double bootstrap_block_s = 5.0;  // block length (samples are correlated along a turn), s
  uint64_t seed = 1;               // bootstrap random seed
  // replicates fitted on this many threads (the result is the same for any number)
  int bootstrap_threads = 2;
  double inclination_deg = kNaN;        // magnetic dip for b_z; NaN: dipole model at the GPS fix
  double default_inclination_deg = 65;  // used when NaN above and there is no GPS, deg
  double inclination_sigma_deg = 5.0;   // its uncertainty (dipole model error), deg
  // Level with the IMU's roll/pitch shifted to the gyro's (EstimateTiltCorrection).
  bool level_from_gyro = true;
};

// The circling part of a recording, as sample indices into Drive::imu [begin, end).
struct CirclesSegment {
  size_t begin = 0, end = 0;
  double t_begin_s = kNaN, t_end_s = kNaN;
  double gyro_sweep_rad = 0;  // integral of gyro z over the segment (signed)
  // The VN-100's yaw change over the segment (signed, clockwise), each step unwrapped about the
  // gyro's step (a 1 Hz IMU turning at 20 deg/s steps 20 deg); NaN without the IMU's yaw.
  double yaw_sweep_rad = kNaN;
  double mean_rate_rad_s = 0;
};

// Lab's 2-D form, in the levelled frame.
struct EllipseFit {
  Eigen::Vector2d centre_gauss = Eigen::Vector2d::Zero();
  double semi_major_gauss = 0, semi_minor_gauss = 0;
  double tilt_rad = 0;  // angle of the major axis from +x towards +y
  // Symmetric, det 1: rotate by -tilt, scale by sqrt(minor/major) and sqrt(major/minor), back.
  Eigen::Matrix2d soft_iron = Eigen::Matrix2d::Identity();
  double field_gauss = 0;          // corrected radius sqrt(major * minor)
  double residual_rms_gauss = 0;   // RMS of |S (u - c)| - field
  double residual_rel = 0;         // residual_rms / field
  double radius_spread_rel = 0;    // (p95 - p5) of the corrected radius / field
  double heading_sweep_turns = 0;  // unwrapped angle of the corrected field, turns
};

// Full 3x3 ellipsoid fit of the raw vectors (algebraic quadric fit).
struct EllipsoidFit {
  bool valid = false;             // false: not an ellipsoid (or numerically degenerate)
  bool well_conditioned = false;  // false: the data are (nearly) planar; z parts unreliable
  double condition = 0;           // 2nd-smallest / smallest singular value of the design
  Eigen::Vector3d centre_gauss = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();  // symmetric, det 1
  double field_gauss = 0;
  double residual_rms_gauss = 0;
  double residual_rel = 0;
};

struct MagCalibrationResult {
  CirclesSegment circles;
  double mean_roll_rad = 0, mean_pitch_rad = 0;  // levelling rotation used for the 2-D fit
  TiltCorrection tilt_correction;                // the shift in it (if level_from_gyro)
  double inclination_deg = 0;                    // assumed dip
  std::string inclination_source;                // "dipole model at lat .. lon ..", "option"
  // Where the circles were (the GPS fix the dipole model is taken at); NaN without GPS.
  double gps_lat_deg = kNaN, gps_lon_deg = kNaN;
  EllipseFit ellipse;
  EllipsoidFit ellipsoid;
  double body_fit_rms_gauss = kNaN;  // RMS residual of the body-frame refinement
  Calibration calibration;           // hard/soft iron in body frame; other keys default
  Calibration sigma;                 // 1-sigma, moving-block bootstrap
  int bootstrap_used = 0;
  std::vector<std::string> notes;
};

// Finds the longest stretch of sustained turning of one sign. An error when none reaches
// options.min_turns of gyro-integrated heading. Windows and gaps are in seconds, each sample's
// rate held to the next sample: valid at any IMU rate from 1 Hz up.
Status FindCircles(const std::vector<ImuSample>& imu, const CalibrationOptions& options,
                   CirclesSegment* segment);

// 2-D direct ellipse fit (Fitzgibbon, in Halir-Flusser's stable form). False if the points do
// not determine an ellipse.
bool FitEllipse(const std::vector<Eigen::Vector2d>& points, EllipseFit* fit);
// Algebraic quadric fit; fills validity and conditioning.
void FitEllipsoid(const std::vector<Eigen::Vector3d>& points, EllipsoidFit* fit);

// Finds the circles in drive, fits, checks the data can support a calibration.
Status CalibrateMagnetometer(const Drive& drive, const CalibrationOptions& options,
                             MagCalibrationResult* result);

}  // namespace navfuse
