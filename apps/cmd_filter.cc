// navfuse filter DRIVE... [--calibration FILE] -o OUTDIR: the complementary-filter baseline.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "apps/commands.h"
#include "estimator/baseline.h"
#include "estimator/mag_calibration.h"
#include "estimator/summary.h"

namespace navfuse::apps {

void AddFilterCommand(CLI::App& app) {
  struct Args {
    InputFlags input;
    std::string out_dir;
    std::string calibration_path;
    FilterOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "filter",
      "the complementary-filter baseline: magnetometer, gyro and filter headings, "
      "speed from accel, dead reckoning, lateral check and x_c, metrics against GPS");
  AddInputOptions(sub, &args->input);
  sub->add_option("-o,--output", args->out_dir, "output folder")->required();
  sub->add_option("--calibration", args->calibration_path,
                  "calibration.json (or a summary.json) from navfuse calibrate; default: "
                  "calibrate on circles found in the drive itself, else none");
  FilterOptions& o = args->options;
  sub->add_option("--crossover", o.crossover_hz, "complementary-filter crossover (Hz)")
      ->capture_default_str();
  sub->add_option("--sample-rate", o.sample_rate_hz,
                  "resample the IMU to this rate (Hz); 0: its median rate")
      ->capture_default_str();
  sub->add_option("--heading-offset", o.heading_offset_deg,
                  "D = declination + mount yaw (deg); default: from GPS course");
  sub->add_option("--min-course-speed", o.min_course_speed_m_s,
                  "GPS course used above this speed (m/s)")
      ->capture_default_str();
  sub->callback([args]() {
    Drive drive = ReadInputs(args->input);
    Calibration mag_cal;
    std::string cal_source = "none (raw magnetometer)";
    if (!args->calibration_path.empty()) {
      std::ifstream f(args->calibration_path);
      if (!f) throw CommandError{args->calibration_path + ": cannot read", 1};
      nlohmann::json j;
      try {
        f >> j;
      } catch (const nlohmann::json::exception& e) {
        throw CommandError{args->calibration_path + ": not JSON: " + e.what(), 1};
      }
      std::string err = CalibrationFromJson(j, &mag_cal);
      if (!err.empty()) throw CommandError{args->calibration_path + ": " + err, 1};
      cal_source = args->calibration_path;
    } else {
      MagCalibrationResult mr;
      if (CalibrateMagnetometer(drive, CalibrationOptions(), &mr).ok()) {
        mag_cal = mr.calibration;
        cal_source = "circles found in the drive itself";
      }
    }
    BaselineResult r;
    Status st = RunBaseline(drive, mag_cal, args->options, &r);
    if (!st.ok()) {
      std::string what = args->input.paths.empty() ? "" : args->input.paths.front() + ": ";
      throw CommandError{what + st.message(), 1};
    }
    std::error_code ec;
    std::filesystem::create_directories(args->out_dir, ec);
    if (ec) throw CommandError{args->out_dir + ": cannot create: " + ec.message(), 1};
    st = WriteBaselineCsvs(r, args->out_dir);
    if (!st.ok()) throw CommandError{st.message(), 1};

    Summary s;
    s.command = "filter";
    s.inputs = drive.sources.empty() ? args->input.paths : drive.sources;
    s.calibration = r.calibration;
    s.has_sigma = true;
    s.sigma = r.sigma;
    s.metrics = BaselineMetricsJson(r);
    s.solver = {{"method", "complementary filter (causal, first order)"},
                {"calibration_source", cal_source}};
    s.options = FilterOptionsToJson(args->options);
    s.notes = r.notes;
    s.notes.push_back("calibration: " + cal_source);
    st = WriteSummaryJson(s, args->out_dir + "/summary.json");
    if (!st.ok()) throw CommandError{st.message(), 1};

    std::printf("heading error against GPS course (RMS deg, offset deg):\n");
    for (const auto& [name, e] : r.heading_errors)
      std::printf("  %-15s %7.2f %8.2f  (%zu fixes)\n", name.c_str(), e.rms_deg, e.offset_deg,
                  e.count);
    std::printf(
        "dead reckoning (accel speed) error: 60 s %.1f m, 120 s %.1f m, end %.1f m "
        "(%.1f%% of %.0f m)\n",
        r.dr_accel.at_60_s_m, r.dr_accel.at_120_s_m, r.dr_accel.at_end_m,
        r.dr_accel.end_percent_of_distance, r.dr_accel.distance_m);
    std::printf("x_c %.2f m (sigma %.2f), lateral corr %.2f gain %.2f\n", r.lateral.x_c_m,
                r.lateral.x_c_sigma_m, r.lateral.correlation, r.lateral.gain);
    std::printf("wrote %s/trajectory.csv and summary.json\n", args->out_dir.c_str());
  });
}

}  // namespace navfuse::apps
