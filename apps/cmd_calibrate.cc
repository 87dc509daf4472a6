// navfuse calibrate CIRCLES... -o OUTDIR: magnetometer hard/soft iron from a circles run, with
// the exports other tools load; --send-to writes it into a connected VN-100.
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "apps/verdict_flags.h"
#include "apps/vn100_send.h"
#include "estimator/outputs/exports.h"

namespace navfuse::apps {

void AddCalibrateCommand(CLI::App& app) {
  struct Args {
    InputFlags input;
    JobFlags job;
    CalibrationOptions options;
    VerdictOptions verdict;
    Vn100SendFlags send;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "magnetometer calibration from a circles run: finds the circling part, 2-D ellipse and "
      "3-D ellipsoid fits; writes calibration.json/.yaml, VN-100/ArduPilot/PX4/MATLAB exports, "
      "summary.json and report.html");
  AddInputOptions(sub, &args->input);
  AddOutputOption(sub, &args->job);
  CalibrationOptions& o = args->options;
  sub->add_option("--min-turns", o.min_turns, "heading sweep the circles must cover (turns)")
      ->capture_default_str();
  sub->add_option("--min-turn-rate", o.min_turn_rate_rad_s,
                  "sustained |yaw rate| that counts as circling (rad/s)")
      ->capture_default_str();
  sub->add_option("--inclination", o.inclination_deg,
                  "magnetic dip for b_z (deg); default: dipole model at the GPS position");
  sub->add_flag_callback(
      "--level-by-imu", [&o]() { o.level_from_gyro = false; },
      "level the circles by the IMU's own roll/pitch, not shifted to agree with the gyro");
  sub->add_option("--bootstrap", o.bootstrap_samples, "bootstrap replicates for sigma")
      ->capture_default_str();
  sub->add_option("--seed", o.seed, "bootstrap random seed")->capture_default_str();
  sub->add_option("--send-to", args->send.device,
                  "then write the calibration into the VN-100 on this serial port (register 23, "
                  "then $VNWNV unless --no-save)");
  AddVn100SendOptions(sub, &args->send);
  AddVerdictOptions(sub, &args->verdict);
  sub->callback([args]() {
    JobRequest request = MakeJobRequest("calibrate", args->input, args->job);
    const Drive drive = ReadInputs(args->input, &request.steps);
    request.calibration_options = args->options;
    request.verdict_options = args->verdict;
    RunJobOrThrow(RunCalibrateJob, drive, request);
    if (!args->send.device.empty())
      SendCalibrationFile(args->job.out_dir + "/calibration.json", args->send);
  });
}

}  // namespace navfuse::apps
