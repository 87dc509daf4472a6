// Calibration: the global quantities every estimator reports and TRUTH.json holds, under the
// DESIGN.md "calibration" keys, so an estimate can be held against the truth field by field.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace navfuse {

struct Calibration {
  Eigen::Vector3d hard_iron_gauss = Eigen::Vector3d::Zero();  // b: corrected = S (m - b)
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();    // S
  double heading_offset_deg = 0.0;  // D: magnetic heading = psi - D (declination + mount yaw)
  double gyro_bias_rad_s = 0.0;     // z gyro bias, mean over the drive
  double accel_bias_m_s2 = 0.0;     // x accel bias, mean over the drive
  double velocity_scale = 1.0;      // s_a: accel scale
  double x_c_m = 0.0;               // IMU ahead of the centre of rotation (rear axle), m
  double gps_time_offset_s = 0.0;   // a fix logged at t was taken at t - tau on the IMU clock
  double gps_antenna_x_m = 0.0;     // GPS antenna ahead of the rear axle, m
};

// {"hard_iron_gauss": [...], "soft_iron": [[...]...], ...}; with sigma given, a "sigma" object
// with the same keys is added.
nlohmann::json CalibrationToJson(const Calibration& c, const Calibration* sigma = nullptr);
// Reads the keys present (missing keys keep c's values). Returns an error text, empty on success.
std::string CalibrationFromJson(const nlohmann::json& j, Calibration* c,
                                Calibration* sigma = nullptr);

}  // namespace navfuse
