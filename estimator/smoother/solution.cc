#include "estimator/smoother/solution.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "drivers/format.h"
#include "estimator/smoother/noise_adaptation.h"

namespace navfuse {
namespace smoother {

Eigen::Matrix3d NormalisedSoftIron(const std::array<double, 3>& h, const std::array<double, 3>& v) {
  Eigen::Matrix3d m;
  m << h[0], h[1], v[0], h[1], h[2], v[1], v[0], v[1], v[2];
  const double k = std::sqrt(std::max(1e-12, h[0] * h[2] - h[1] * h[1]));
  return Eigen::Matrix3d(m / k);
}

void SummariseSolve(const Prepared& p, const SmootherOptions& o, const SmootherOptions& eff,
                    const Built& built, SmootherResult* result) {
  result->lateral_noise_m_s2_rts = eff.noise.lateral_noise_m_s2_rts;
  result->accel_bias_walk_m_s2_rts = eff.noise.accel_bias_walk_m_s2_rts;
  result->mag_sigma_1s_rad = eff.noise.mag_sigma_1s_rad;
  if (o.model.estimate_vertical_iron && !o.model.estimate_vertical_coupling)
    result->notes.push_back(
        "soft iron S_xz, S_yz held at 0 (sigma 0: not estimated): no drive tells them from the "
        "horizontal hard iron, which is therefore the effective centre heading needs");
  result->gps_used = built.gps_used;
  result->gps_velocity_used = built.gps_velocity_used;
  if (built.gps_velocity_used > 0)
    result->notes.push_back(Printf(
        "GPS: the receiver's speed and course used at %zu of %zu fixes (sigma %.2f m/s x HDOP "
        "per axis; below %.1f m/s left out)",
        built.gps_velocity_used, built.gps_used, o.noise.gps_velocity_sigma_m_s,
        o.model.gps_velocity_min_speed_m_s));
  for (const FixPoint& f : p.fixes) result->gps_excluded += f.excluded;
  result->gps_altitude_suspect = p.gps_altitude_suspect;
}

void WriteSolution(const Prepared& p, const SmootherOptions& o, const State& s,
                   SmootherResult* result) {
  result->frame = p.frame;
  const int K = p.num_knots;
  result->knots.resize(K);
  // b_a is solved against the IMU's own pitch, which carries the accelerometer's bias (its
  // level is the accelerometer's): g sin(pitch) holds b_x in it. Reported against the gyro's
  // level instead, where the correction found one: a pitch shift d (added to the IMU's) moves
  // g sin(pitch) by g d, and b_a by -g d.
  const bool ba_levelled = o.model.use_imu_attitude && p.tilt.applied;
  const double ba_shift = ba_levelled ? -kGravity * p.tilt.pitch_rad : 0.0;
  for (int k = 0; k < K; ++k) {
    SmootherKnot& n = result->knots[k];
    n.t_s = p.t0_unix + k * p.dt;
    n.east_m = s.position[k][0];
    n.north_m = s.position[k][1];
    n.heading_rad = s.heading[k];
    n.speed_m_s = s.speed[k];
    const int j = std::min(p.num_bias - 1, static_cast<int>(std::floor(k * p.dt / p.bias_dt)));
    n.gyro_bias_rad_s = s.gyro_bias[j];
    n.accel_bias_m_s2 = s.accel_bias[j] + ba_shift;
    n.stationary = p.stationary[k];
    result->stationary_knots += p.stationary[k];
  }
  Calibration& c = result->calibration;
  const std::vector<FieldResidualSample> field = FieldResidualSamples(p, s);
  for (int k = 0; k < K; ++k) {
    SmootherKnot& n = result->knots[k];
    n.mag_used = p.mag_ok[k];
    if (!p.mag_measured[k]) continue;
    n.field_along_gauss = field[k].along_gauss;
    n.field_across_gauss = field[k].across_gauss;
  }
  result->field_residual = AnalyseFieldResidual(field);
  c.hard_iron_gauss = Eigen::Vector3d(s.hard_iron[0], s.hard_iron[1], s.hard_iron[2]);
  c.soft_iron = NormalisedSoftIron(s.soft_h, s.soft_v);
  result->horizontal_field_gauss = 1.0 / SoftIronScale(s);
  c.heading_offset_deg = Wrap(s.heading_offset) / kDeg;
  c.velocity_scale = s.velocity_scale;
  c.x_c_m = s.x_c;
  c.gps_time_offset_s = s.time_offset;
  c.gps_antenna_x_m = s.antenna_x;
  c.gyro_bias_rad_s = std::accumulate(s.gyro_bias.begin(), s.gyro_bias.end(), 0.0) / p.num_bias;
  c.accel_bias_m_s2 =
      std::accumulate(s.accel_bias.begin(), s.accel_bias.end(), 0.0) / p.num_bias + ba_shift;
  result->lateral_bias_m_s2 = s.lateral_bias;
  result->accel_x_arm_m = *AccelXArm(s, o.model.accel_x_arm_is_x_c);
  result->mount_yaw_deg = s.mount_yaw / kDeg;

  Calibration& sg = result->sigma;
  sg.hard_iron_gauss.setConstant(kNaN);
  sg.soft_iron.setConstant(kNaN);
  sg.heading_offset_deg = sg.gyro_bias_rad_s = sg.accel_bias_m_s2 = sg.velocity_scale = sg.x_c_m =
      sg.gps_time_offset_s = sg.gps_antenna_x_m = kNaN;
}

}  // namespace smoother
}  // namespace navfuse
