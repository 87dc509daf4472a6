// SimulatorOptions by the names TRUTH.json prints them under ("options", "noise"): the visitors
// of estimator/common/option_json.h, for TRUTH.json and for setting options by name (the Python
// module's simulate). hard_iron_gauss and soft_iron are not in them (vector and matrix).
#pragma once

#include "estimator/common/option_json.h"
#include "estimator/simulation/simulator.h"

namespace navfuse {

// TRUTH.json "options" (but the iron).
struct SimulatorOptionFields {
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    f("seed", o.seed);
    f("duration_s", o.duration_s);
    f("laps", o.laps);
    f("start_unix_s", o.start_unix_s);
    f("imu_rate_hz", o.imu_rate_hz);
    f("gps_rate_hz", o.gps_rate_hz);
    f("truth_csv_rate_hz", o.truth_csv_rate_hz);
    f("circles", o.circles);
    f("circle_radius_m", o.circle_radius_m);
    f("circle_speed_m_s", o.circle_speed_m_s);
    f("circles_clockwise", o.circles_clockwise);
    f("start_rest_s", o.start_rest_s);
    f("pause_after_circles_s", o.pause_after_circles_s);
    f("end_rest_s", o.end_rest_s);
    f("max_speed_m_s", o.max_speed_m_s);
    f("accel_max_m_s2", o.accel_max_m_s2);
    f("brake_max_m_s2", o.brake_max_m_s2);
    f("turn_radius_m", o.turn_radius_m);
    f("lateral_accel_max_m_s2", o.lateral_accel_max_m_s2);
    f("light_stops", o.light_stops);
    f("hill_grade_deg", o.hill_grade_deg);
    f("road_camber_deg", o.road_camber_deg);
    f("road_camber_length_m", o.road_camber_length_m);
    f("x_c_m", o.x_c_m);
    f("mount_roll_deg", o.mount_roll_deg);
    f("mount_pitch_deg", o.mount_pitch_deg);
    f("mount_yaw_deg", o.mount_yaw_deg);
    f("pitch_per_accel_deg", o.pitch_per_accel_deg);
    f("roll_per_lateral_accel_deg", o.roll_per_lateral_accel_deg);
    f("gps_antenna_x_m", o.gps_antenna_x_m);
    f("gyro_bias_z_rad_s", o.gyro_bias_z_rad_s);
    f("gyro_bias_x_rad_s", o.gyro_bias_x_rad_s);
    f("gyro_bias_y_rad_s", o.gyro_bias_y_rad_s);
    f("velocity_scale", o.velocity_scale);
    f("accel_bias_x_m_s2", o.accel_bias_x_m_s2);
    f("accel_bias_y_m_s2", o.accel_bias_y_m_s2);
    f("accel_bias_z_m_s2", o.accel_bias_z_m_s2);
    f("ahrs_yaw_offset_deg", o.ahrs_yaw_offset_deg);
    f("ahrs_yaw_error_amplitude_deg", o.ahrs_yaw_error_amplitude_deg);
    f("ahrs_tilt_from_accel", o.ahrs_tilt_from_accel);
    f("ahrs_pitch_bias_deg", o.ahrs_pitch_bias_deg);
    f("ahrs_pitch_per_accel_deg", o.ahrs_pitch_per_accel_deg);
    f("ahrs_pitch_accel_time_s", o.ahrs_pitch_accel_time_s);
    f("ahrs_roll_bias_deg", o.ahrs_roll_bias_deg);
    f("gps_latency_s", o.gps_latency_s);
    f("gps_rmc", o.gps_rmc);
    f("gps_fix_quality", o.gps_fix_quality);
  }
};

// TRUTH.json "noise" (but the per-sample sigmas it derives).
struct SimulatorNoiseFields {
  template <class O, class F>
  void operator()(O& o, F&& f) const {
    f("gyro_noise_deg_s_rthz", o.gyro_noise_deg_s_rthz);
    f("gyro_bias_walk_rad_s_rts", o.gyro_bias_walk_rad_s_rts);
    f("gyro_vibration_rad_s", o.gyro_vibration_rad_s);
    f("gyro_vibration_per_speed", o.gyro_vibration_per_speed);
    f("gyro_z_vibration_per_speed", o.gyro_z_vibration_per_speed);
    f("accel_noise_mg_rthz", o.accel_noise_mg_rthz);
    f("accel_bias_walk_m_s2_rts", o.accel_bias_walk_m_s2_rts);
    f("vibration_idle_m_s2", o.vibration_idle_m_s2);
    f("vibration_per_speed_m_s2", o.vibration_per_speed_m_s2);
    f("mag_noise_gauss", o.mag_noise_gauss);
    f("mag_disturbances", o.mag_disturbances);
    f("mag_disturbance_gauss", o.mag_disturbance_gauss);
    f("mag_disturbance_s", o.mag_disturbance_s);
    f("mag_environment_gauss", o.mag_environment_gauss);
    f("mag_environment_length_m", o.mag_environment_length_m);
    f("mag_street_gauss", o.mag_street_gauss);
    f("ahrs_yaw_drift_deg_rts", o.ahrs_yaw_drift_deg_rts);
    f("ahrs_noise_deg", o.ahrs_noise_deg);
    f("imu_jitter_s", o.imu_jitter_s);
    f("imu_drop_probability", o.imu_drop_probability);
    f("gps_latency_jitter_s", o.gps_latency_jitter_s);
    f("gps_white_sigma_m", o.gps_white_sigma_m);
    f("gps_wander_sigma_m", o.gps_wander_sigma_m);
    f("gps_wander_tau_s", o.gps_wander_tau_s);
    f("gps_vertical_factor", o.gps_vertical_factor);
    f("hdop_mean", o.hdop_mean);
    f("hdop_sigma", o.hdop_sigma);
    f("gps_outlier_probability", o.gps_outlier_probability);
    f("gps_outlier_min_m", o.gps_outlier_min_m);
    f("gps_outlier_max_m", o.gps_outlier_max_m);
    f("gps_dropout_start_fraction", o.gps_dropout_start_fraction);
    f("gps_dropout_s", o.gps_dropout_s);
    f("gps_frozen_probability", o.gps_frozen_probability);
    f("gps_static_hold", o.gps_static_hold);
    f("gps_speed_sigma_m_s", o.gps_speed_sigma_m_s);
  }
};

}  // namespace navfuse
