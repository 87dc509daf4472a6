#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "apps/commands.h"
#include "estimator/simulation/simulator.h"

namespace navfuse::apps {
namespace {

// "a,b,c" -> exactly n numbers, or CommandError naming the option.
std::vector<double> ParseList(const std::string& text, size_t n, const std::string& option) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (cell.empty() || *end != '\0')
      throw CommandError{option + ": '" + cell + "' is not a number", 2};
    v.push_back(x);
  }
  if (v.size() != n)
    throw CommandError{option + ": expected " + std::to_string(n) + " comma-separated numbers", 2};
  return v;
}

// The simulate command's flags: SimulatorOptions set directly, and the lists and switches the
// callback turns into them (ApplyFlags).
struct Flags {
  SimulatorOptions o;
  std::string log_path, truth_path;
  std::string hard_iron, soft_iron, mount_tilt;
  bool noise_free = false, planar = false, no_outliers = false, no_dropout = false;
  bool no_frozen = false, no_hold = false, no_disturbances = false, left = false;
  bool gga_only = false;
  bool no_lights = false, flat = false;
};

// The route: circles, loop, lights, hills.
void AddRouteOptions(CLI::App* sub, Flags* f) {
  SimulatorOptions& o = f->o;
  sub->add_option("--circles", o.circles, "calibration circles before the loop")
      ->capture_default_str();
  sub->add_option("--circle-radius", o.circle_radius_m, "circle radius (m)")->capture_default_str();
  sub->add_option("--circle-speed", o.circle_speed_m_s, "speed on the circles (m/s)")
      ->capture_default_str();
  sub->add_flag("--circles-left", f->left, "drive the circles counter-clockwise");
  sub->add_option("--max-speed", o.max_speed_m_s, "cap on the loop's speeds (m/s)")
      ->capture_default_str();
  sub->add_flag("--no-lights", f->no_lights, "no stops at lights on the loop");
  sub->add_option("--hill-grade", o.hill_grade_deg, "steepest road grade of the hills (deg)")
      ->capture_default_str();
  sub->add_flag("--flat", f->flat, "no hills");
}

// The vehicle's truth and the IMU's errors.
void AddVehicleOptions(CLI::App* sub, Flags* f) {
  SimulatorOptions& o = f->o;
  sub->add_option("--x-c", o.x_c_m, "IMU ahead of the rear axle (m)")->capture_default_str();
  sub->add_option("--mount-tilt", f->mount_tilt, "IMU mounting roll,pitch (deg)");
  sub->add_option("--mount-yaw", o.mount_yaw_deg, "IMU mounting yaw (deg, adds to D)")
      ->capture_default_str();
  sub->add_option("--antenna-x", o.gps_antenna_x_m, "GPS antenna ahead of the rear axle (m)")
      ->capture_default_str();
  sub->add_option("--velocity-scale", o.velocity_scale, "accel x scale s_a (s_a a_x - b_a = f_x)")
      ->capture_default_str();
  sub->add_option("--accel-bias", o.accel_bias_x_m_s2, "accel x bias b_a at the start (m/s^2)")
      ->capture_default_str();
  sub->add_option("--gyro-bias", o.gyro_bias_z_rad_s, "gyro z bias at the start (rad/s)")
      ->capture_default_str();
  sub->add_option("--gyro-bias-walk", o.gyro_bias_walk_rad_s_rts,
                  "gyro z bias random walk (rad/s per sqrt(s))")
      ->capture_default_str();
  sub->add_option("--gyro-noise", o.gyro_noise_deg_s_rthz, "gyro noise density (deg/s/sqrt(Hz))")
      ->capture_default_str();
  sub->add_option("--accel-noise", o.accel_noise_mg_rthz, "accel noise density (mg/sqrt(Hz))")
      ->capture_default_str();
  sub->add_option("--vibration", o.vibration_idle_m_s2, "accel vibration sigma at idle (m/s^2)")
      ->capture_default_str();
  sub->add_option("--hard-iron", f->hard_iron, "hard iron bx,by,bz (gauss)");
  sub->add_option("--soft-iron", f->soft_iron, "soft iron S, 9 numbers row by row");
  sub->add_option("--mag-noise", o.mag_noise_gauss, "magnetometer noise sigma (gauss)")
      ->capture_default_str();
  sub->add_flag("--no-mag-disturbances", f->no_disturbances, "no transient magnetic fields");
  sub->add_option("--mag-environment", o.mag_environment_gauss,
                  "roadside field sigma per axis (gauss), correlated along the road")
      ->capture_default_str();
  sub->add_option("--mag-environment-length", o.mag_environment_length_m,
                  "correlation length of the roadside field (m)")
      ->capture_default_str();
  sub->add_option("--mag-street", o.mag_street_gauss,
                  "sigma per axis of a field each street holds from turn to turn (gauss)")
      ->capture_default_str();
  sub->add_option("--ahrs-yaw-offset", o.ahrs_yaw_offset_deg,
                  "VN-100 yaw field minus true heading (deg)")
      ->capture_default_str();
  sub->add_option("--ahrs-pitch-per-accel", o.ahrs_pitch_per_accel_deg,
                  "VN-100 pitch error per m/s^2 of forward acceleration, low-passed over "
                  "--ahrs-pitch-accel-time (deg; the recordings show about 2 over 16 s)")
      ->capture_default_str();
  sub->add_option("--ahrs-pitch-accel-time", o.ahrs_pitch_accel_time_s,
                  "time constant of that pitch error (s; 0: instantaneous)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

// The GPS puck's errors and defects.
void AddGpsOptions(CLI::App* sub, Flags* f) {
  SimulatorOptions& o = f->o;
  sub->add_option("--gps-sigma,--gps-white-sigma", o.gps_white_sigma_m,
                  "GPS white error per axis at HDOP 1 (m), scaled by HDOP")
      ->capture_default_str();
  sub->add_option("--gps-wander", o.gps_wander_sigma_m, "GPS slow wander sigma per axis (m)")
      ->capture_default_str();
  sub->add_option("--gps-wander-tau", o.gps_wander_tau_s, "GPS wander time constant (s)")
      ->capture_default_str();
  sub->add_option("--hdop", o.hdop_mean, "mean HDOP")->capture_default_str();
  sub->add_option("--gps-latency", o.gps_latency_s, "GPS receive time - fix time (s)")
      ->capture_default_str();
  sub->add_option("--gps-outlier-probability", o.gps_outlier_probability, "outliers per fix")
      ->capture_default_str();
  sub->add_flag("--no-gps-outliers", f->no_outliers, "no GPS outliers");
  sub->add_option("--gps-dropout", o.gps_dropout_s, "length of the GPS dropout (s)")
      ->capture_default_str();
  sub->add_option("--gps-dropout-at", o.gps_dropout_start_fraction,
                  "dropout start as a fraction of the duration")
      ->capture_default_str();
  sub->add_flag("--no-gps-dropout", f->no_dropout, "no GPS dropout");
  sub->add_flag("--no-gps-frozen", f->no_frozen, "no repeated (frozen) GPS fixes");
  sub->add_flag("--no-static-hold", f->no_hold, "the puck does not pin its position when stopped");
  sub->add_flag("--gga-only", f->gga_only,
                "no $GPRMC after each $GPGGA (no receiver speed or course, like the recordings)");
  sub->add_flag("--noise-free", f->noise_free,
                "zero every random part (overrides the noise options); systematic truth stays");
  sub->add_flag("--planar", f->planar,
                "flat road, no mount tilt, no body pitch/roll: the planar model holds exactly");
}

// f's options with its lists and switches applied (CommandError on a bad list).
SimulatorOptions ApplyFlags(const Flags& f) {
  SimulatorOptions o = f.o;
  if (!f.hard_iron.empty()) {
    const auto v = ParseList(f.hard_iron, 3, "--hard-iron");
    o.hard_iron_gauss = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (!f.soft_iron.empty()) {
    const auto v = ParseList(f.soft_iron, 9, "--soft-iron");
    for (int i = 0; i < 9; ++i) o.soft_iron(i / 3, i % 3) = v[i];
  }
  if (!f.mount_tilt.empty()) {
    const auto v = ParseList(f.mount_tilt, 2, "--mount-tilt");
    o.mount_roll_deg = v[0];
    o.mount_pitch_deg = v[1];
  }
  if (f.left) o.circles_clockwise = false;
  if (f.no_lights) o.light_stops = false;
  if (f.flat) o.hill_grade_deg = 0;
  if (f.no_outliers) o.gps_outlier_probability = 0;
  if (f.no_dropout) o.gps_dropout_start_fraction = -1;
  if (f.no_frozen) o.gps_frozen_probability = 0;
  if (f.no_hold) o.gps_static_hold = false;
  if (f.gga_only) o.gps_rmc = false;
  if (f.no_disturbances) o.mag_disturbances = 0;
  if (f.noise_free) o = NoiseFreeOptions(o);
  if (f.planar) o = PlanarOptions(o);
  return o;
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  SimulatorOptions& o = f->o;
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "simulate a drive with known truth: circles, then a city loop; VN-100 $VNYMR at 40 Hz and "
      "GPS $GPGGA/$GPRMC at 1 Hz as a drive log, TRUTH.json and the truth trajectory beside it");
  sub->add_option("-o,--output", f->log_path, "drive log to write")->required();
  sub->add_option(
         "--truth", f->truth_path,
         "TRUTH.json to write; the truth trajectory goes beside it as <name>_trajectory.csv")
      ->required();
  sub->add_option("--seed", o.seed, "random seed (same seed, same bytes)")->capture_default_str();
  sub->add_option("--duration", o.duration_s,
                  "drive length (s): circles first, the loop sized to fit")
      ->capture_default_str();
  sub->add_option("--laps", o.laps,
                  "times round the city loop, the loop sized so that they fill the duration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--start-time", o.start_unix_s, "first IMU epoch, Unix s")->capture_default_str();
  sub->add_option("--imu-rate", o.imu_rate_hz, "IMU output rate (Hz)")->capture_default_str();
  sub->add_option("--gps-rate", o.gps_rate_hz, "GPS fix rate (Hz)")->capture_default_str();
  sub->add_option("--truth-rate", o.truth_csv_rate_hz,
                  "truth trajectory rows per second (0: every IMU epoch)")
      ->capture_default_str();
  sub->add_option("--lat", o.origin_lat_deg, "start latitude (deg)")->capture_default_str();
  sub->add_option("--lon", o.origin_lon_deg, "start longitude (deg)")->capture_default_str();
  sub->add_option("--declination", o.declination_deg, "magnetic declination (deg, east +)")
      ->capture_default_str();
  sub->add_option("--inclination", o.inclination_deg, "magnetic inclination (deg)")
      ->capture_default_str();
  sub->add_option("--field", o.field_gauss, "total Earth field (gauss)")->capture_default_str();
  AddRouteOptions(sub, f.get());
  AddVehicleOptions(sub, f.get());
  AddGpsOptions(sub, f.get());

  sub->callback([f]() {
    const SimulatorOptions o = ApplyFlags(*f);
    const std::string err = CheckSimulatorOptions(o);
    if (!err.empty()) throw CommandError{"simulate: " + err, 2};

    const SimulatedDrive sim = Simulate(o);
    Status st = WriteSimulation(sim, f->log_path, f->truth_path);
    if (!st.ok()) throw CommandError{st.message(), 1};
    const SimulationSummary& s = sim.summary;
    std::printf(
        "wrote %s: %zu lines, %.1f s, %.2f km, %d circles, %d turns, %d light stops "
        "(%d stops), max %.1f m/s, max grade %.1f deg, end %.1f m from start%s\n",
        f->log_path.c_str(), sim.drive.lines.size(), s.duration_s, s.distance_m / 1000.0, s.circles,
        s.loop_turns, s.light_stops, s.stops, s.max_speed_m_s, s.max_grade_deg, s.end_to_start_m,
        s.loop_complete ? "" : " (loop cut by --duration)");
    std::printf(
        "  IMU %d samples (%d dropped), GPS %d epochs: %d outliers, %d frozen, %d held, "
        "%d without fix\n",
        s.imu_samples, s.imu_dropped, s.gps_fixes, s.gps_outliers, s.gps_frozen, s.gps_held,
        s.gps_no_fix);
    std::printf("wrote %s and %s\n", f->truth_path.c_str(),
                TruthTrajectoryPathFor(f->truth_path).c_str());
  });
}

}  // namespace navfuse::apps
