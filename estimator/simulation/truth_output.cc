// The simulation's truth files: TRUTH.json and the truth trajectory.csv.
#include <algorithm>
#include <cmath>
#include <fstream>

#include "drivers/drive_log.h"
#include "estimator/common/numeric.h"
#include "estimator/simulation/simulator.h"
#include "estimator/simulation/simulator_fields.h"

namespace navfuse {

Trajectory TruthTrajectory(const SimulatedDrive& sim) {
  Trajectory t;
  t.extra_columns = {"yaw_rate_rad_s",    "yaw_accel_rad_s2", "accel_m_s2", "grade_deg",
                     "pitch_deg",         "roll_deg",         "up_m",       "distance_m",
                     "gyro_bias_z_rad_s", "accel_bias_x_m_s2"};
  const SimulatorOptions& o = sim.options;
  int stride = 1;
  if (o.truth_csv_rate_hz > 0 && o.truth_csv_rate_hz < o.imu_rate_hz)
    stride = std::max(1, static_cast<int>(std::llround(o.imu_rate_hz / o.truth_csv_rate_hz)));
  // Fixed decimals keep the file small and identical across runs.
  auto r6 = [](double x) { return std::round(x * 1e6) / 1e6; };
  auto r4 = [](double x) { return std::round(x * 1e4) / 1e4; };
  for (size_t k = 0; k < sim.truth.size(); k += stride) {
    const TruthEpoch& e = sim.truth[k];
    TrajectoryRow row;
    row.time_s = e.t_s;
    row.lat_deg = e.lat_deg;
    row.lon_deg = e.lon_deg;
    row.east_m = e.east_m;
    row.north_m = e.north_m;
    row.heading_deg = e.heading_rad / kDeg;
    row.speed_m_s = e.speed_m_s;
    row.extra = {r6(e.yaw_rate_rad_s),
                 r6(e.yaw_accel_rad_s2),
                 r6(e.accel_m_s2),
                 r4(e.grade_rad / kDeg),
                 r4(e.pitch_rad / kDeg),
                 r4(e.roll_rad / kDeg),
                 r4(e.up_m),
                 r4(e.distance_m),
                 r6(e.gyro_bias_z_rad_s * 1e3) / 1e3,
                 r6(e.accel_bias_x_m_s2)};
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json NoiseJson(const SimulatorOptions& o) {
  nlohmann::json j = OptionsToJson(o, SimulatorNoiseFields());
  j["gyro_white_sigma_rad_s"] = o.gyro_noise_deg_s_rthz * kDeg * std::sqrt(o.imu_rate_hz);
  j["accel_white_sigma_m_s2"] = o.accel_noise_mg_rthz * 1e-3 * kGravity * std::sqrt(o.imu_rate_hz);
  return j;
}

nlohmann::json OptionsJson(const SimulatorOptions& o) {
  nlohmann::json soft = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    soft.push_back({o.soft_iron(r, 0), o.soft_iron(r, 1), o.soft_iron(r, 2)});
  nlohmann::json j = OptionsToJson(o, SimulatorOptionFields());
  j["hard_iron_gauss"] = Vec3(o.hard_iron_gauss);
  j["soft_iron"] = soft;
  return j;
}

}  // namespace

nlohmann::json TruthToJson(const SimulatedDrive& sim, const std::string& trajectory_csv_name) {
  const SimulatorOptions& o = sim.options;
  const SimulationSummary& s = sim.summary;
  nlohmann::json j;
  j["calibration"] = CalibrationToJson(sim.calibration);
  j["trajectory_csv"] = trajectory_csv_name;
  j["origin"] = {{"lat_deg", o.origin_lat_deg},
                 {"lon_deg", o.origin_lon_deg},
                 {"alt_m", o.origin_alt_m},
                 {"note",
                  "ENU origin of the truth trajectory: the drive's start, not the first "
                  "GPS fix; compare positions through lat/lon"}};
  const double inc = o.inclination_deg * kDeg;
  j["earth_field"] = {{"declination_deg", o.declination_deg},
                      {"inclination_deg", o.inclination_deg},
                      {"total_gauss", o.field_gauss},
                      {"horizontal_gauss", o.field_gauss * std::cos(inc)},
                      {"vertical_gauss", o.field_gauss * std::sin(inc)}};
  j["noise"] = NoiseJson(o);
  j["options"] = OptionsJson(o);
  nlohmann::json dropouts = nlohmann::json::array();
  for (const auto& d : s.gps_dropouts_s) dropouts.push_back({d.first, d.second});
  j["gps_dropouts_s"] = dropouts;
  j["drive"] = {{"duration_s", s.duration_s},
                {"distance_m", s.distance_m},
                {"circles", s.circles},
                {"loop_turns", s.loop_turns},
                {"light_stops", s.light_stops},
                {"stops", s.stops},
                {"max_speed_m_s", s.max_speed_m_s},
                {"max_grade_deg", s.max_grade_deg},
                {"loop_scale", s.loop_scale},
                {"loop_complete", s.loop_complete},
                {"loop_start_s", s.loop_start_s},
                {"end_to_start_m", s.end_to_start_m},
                {"imu_samples", s.imu_samples},
                {"imu_dropped", s.imu_dropped},
                {"gps_epochs", s.gps_fixes},
                {"gps_outliers", s.gps_outliers},
                {"gps_frozen", s.gps_frozen},
                {"gps_held", s.gps_held},
                {"gps_no_fix", s.gps_no_fix}};
  j["conventions"] =
      "a_x = (f_x + accel_bias_m_s2) / velocity_scale + noise (f_x = V_dot - w^2 x_c + g sin "
      "theta on a flat, level mount); corrected mag = S (m_raw - b); magnetic heading = psi - D; "
      "gyro_bias_rad_s and accel_bias_m_s2 are means over the drive; a GPS fix received at t "
      "was taken at t - gps_time_offset_s";
  return j;
}

std::string TruthTrajectoryPathFor(const std::string& truth_json_path) {
  std::string base = truth_json_path;
  const size_t slash = base.find_last_of('/');
  const size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) base.erase(dot);
  return base + "_trajectory.csv";
}

Status WriteSimulation(const SimulatedDrive& sim, const std::string& log_path,
                       const std::string& truth_json_path) {
  Status st = WriteDriveLog(sim.drive, log_path);
  if (!st.ok()) return st;
  const std::string csv_path = TruthTrajectoryPathFor(truth_json_path);
  const size_t slash = csv_path.find_last_of('/');
  const std::string csv_name = slash == std::string::npos ? csv_path : csv_path.substr(slash + 1);
  {
    std::ofstream out(truth_json_path, std::ios::binary);
    if (!out) return Status::Error(truth_json_path + ": cannot write");
    out << TruthToJson(sim, csv_name).dump(2) << '\n';
    if (!out) return Status::Error(truth_json_path + ": write failed");
  }
  return WriteTrajectoryCsv(TruthTrajectory(sim), csv_path);
}

}  // namespace navfuse
