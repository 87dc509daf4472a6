// navfuse filter DRIVE... [--calibration FILE] -o OUTDIR: the complementary-filter baseline.
#include <memory>

#include "apps/commands.h"

namespace navfuse::apps {

void AddFilterCommand(CLI::App& app) {
  struct Args {
    InputFlags input;
    JobFlags job;
    FilterOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "filter",
      "the complementary-filter baseline: magnetometer, gyro and filter headings, speed from "
      "accel, dead reckoning, lateral check and x_c, metrics against GPS; CSVs, map tracks, "
      "summary.json and report.html");
  AddInputOptions(sub, &args->input);
  AddOutputOption(sub, &args->job);
  AddCalibrationOption(sub, &args->job,
                       "the magnetometer calibration to use; default: calibrate on circles "
                       "found in the drive itself, else none");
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
    JobRequest request = MakeJobRequest("filter", args->input, args->job);
    const Drive drive = ReadInputs(args->input, &request.steps);
    request.filter_options = args->options;
    RunJobOrThrow(RunFilterJob, drive, request);
  });
}

}  // namespace navfuse::apps
