// navfuse smooth DRIVE... [--calibration FILE] -o OUTDIR [--outage LEN:PERIOD] and navfuse
// compare: the factor-graph smoother with the baseline beside it and the GPS-outage evaluation
// built in; compare prints every estimator's metrics side by side.
#include <memory>

#include "apps/commands.h"
#include "apps/verdict_flags.h"

namespace navfuse::apps {
namespace {

void AddSmootherCommand(CLI::App& app, const std::string& name, const std::string& help,
                        JobFunction job) {
  struct Args {
    InputFlags input;
    JobFlags job;
    std::string outage = "60:180";
    SmootherOptions options;
    FilterOptions filter;
    VerdictOptions verdict;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(name, help);
  AddInputOptions(sub, &args->input);
  AddOutputOption(sub, &args->job);
  AddFullRateCsvOption(sub, &args->job);
  AddCalibrationOption(sub, &args->job,
                       "a weak prior on the hard iron, and the baseline's calibration; default: "
                       "the baseline calibrates on circles found in the drive itself");
  sub->add_option("--outage", args->outage,
                  "GPS-outage evaluation LEN:PERIOD (s): re-solve with GPS removed LEN s every "
                  "PERIOD s; 'off' to skip")
      ->capture_default_str();
  SmootherOptions& o = args->options;
  sub->add_option("--knot-interval", o.knots.knot_interval_s, "trajectory knot interval (s)")
      ->capture_default_str();
  sub->add_option("--max-iterations", o.solver.max_iterations, "Levenberg-Marquardt iterations")
      ->capture_default_str();
  sub->add_option("--gyro-pitch-tau", o.model.gyro_pitch_tau_s,
                  "take gravity out of accel x, and level the magnetometer, with the gyro's pitch "
                  "held to the IMU's over this time constant (s): s_a, the GPS time "
                  "offset and the antenna arm then do not take up the IMU pitch's response to "
                  "acceleration; 0: the IMU's own pitch")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--crossover", args->filter.crossover_hz,
                  "the baseline's complementary-filter crossover (Hz)")
      ->capture_default_str();
  AddVerdictOptions(sub, &args->verdict);
  sub->callback([args, name, job]() {
    JobRequest request = MakeJobRequest(name, args->input, args->job);
    if (!ParseOutageSpec(args->outage, &request.outage, &request.outage_enabled))
      throw CommandError{"--outage: expected LEN:PERIOD in seconds with LEN < PERIOD, or off", 2};
    request.outage_text = args->outage;
    request.smoother_options = args->options;
    request.filter_options = args->filter;
    request.verdict_options = args->verdict;
    request.progress = PrintSmootherProgress;
    const Drive drive = ReadInputs(args->input, &request.steps);
    RunJobOrThrow(job, drive, request);
  });
}

}  // namespace

void AddSmoothCommand(CLI::App& app) {
  AddSmootherCommand(app, "smooth",
                     "the factor-graph smoother: calibration, heading, speed, x_c, biases and "
                     "the trajectory jointly, with 1-sigma; GPS-outage evaluation against the "
                     "baseline; exports, map tracks, summary.json and report.html",
                     RunSmoothJob);
}

void AddCompareCommand(CLI::App& app) {
  AddSmootherCommand(app, "compare",
                     "smoother vs complementary filter vs VN-100 vs dead reckoning vs GPS: runs "
                     "the baseline and the smoother and prints the metrics side by side (also "
                     "in summary.json and report.html)",
                     RunCompareJob);
}

}  // namespace navfuse::apps
