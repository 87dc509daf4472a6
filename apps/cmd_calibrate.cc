// navfuse calibrate CIRCLES... -o OUTDIR: magnetometer hard/soft iron from a circles run.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/commands.h"
#include "estimator/mag_calibration.h"
#include "estimator/summary.h"

namespace navfuse::apps {

void AddCalibrateCommand(CLI::App& app) {
  struct Args {
    InputFlags input;
    std::string out_dir;
    CalibrationOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "magnetometer calibration from a circles run: finds the circling part, "
      "2-D ellipse and 3-D ellipsoid fits; writes calibration.json + summary.json");
  AddInputOptions(sub, &args->input);
  sub->add_option("-o,--output", args->out_dir, "output folder")->required();
  CalibrationOptions& o = args->options;
  sub->add_option("--min-turns", o.min_turns, "heading sweep the circles must cover (turns)")
      ->capture_default_str();
  sub->add_option("--min-turn-rate", o.min_turn_rate_rad_s,
                  "sustained |yaw rate| that counts as circling (rad/s)")
      ->capture_default_str();
  sub->add_option("--inclination", o.inclination_deg,
                  "magnetic dip for b_z (deg); default: dipole model at the GPS position");
  sub->add_option("--bootstrap", o.bootstrap_samples, "bootstrap replicates for sigma")
      ->capture_default_str();
  sub->add_option("--seed", o.seed, "bootstrap random seed")->capture_default_str();
  sub->callback([args]() {
    Drive drive = ReadInputs(args->input);
    MagCalibrationResult r;
    Status st = CalibrateMagnetometer(drive, args->options, &r);
    if (!st.ok()) {
      std::string what = args->input.paths.empty() ? "" : args->input.paths.front() + ": ";
      throw CommandError{what + st.message(), 1};
    }
    std::error_code ec;
    std::filesystem::create_directories(args->out_dir, ec);
    if (ec) throw CommandError{args->out_dir + ": cannot create: " + ec.message(), 1};

    nlohmann::json cal = CalibrationToJson(r.calibration, &r.sigma);
    cal["method"] = "2-D ellipse fit of the levelled field on the circles (lab's form)";
    cal["scale_gauge"] = "det of the horizontal 2x2 block of soft_iron = 1";
    cal["field_horizontal_gauss"] = r.ellipse.field_gauss;
    cal["inclination_deg"] = r.inclination_deg;
    st = WriteJsonFile(cal, args->out_dir + "/calibration.json");
    if (!st.ok()) throw CommandError{st.message(), 1};

    Summary s;
    s.command = "calibrate";
    s.inputs = drive.sources.empty() ? args->input.paths : drive.sources;
    s.calibration = r.calibration;
    s.has_sigma = true;
    s.sigma = r.sigma;
    s.metrics = MagCalibrationMetricsJson(r);
    s.solver = {{"method",
                 "direct least-squares ellipse fit (Halir-Flusser), algebraic "
                 "ellipsoid fit; sigma by moving-block bootstrap"},
                {"bootstrap_replicates", r.bootstrap_used}};
    s.options = CalibrationOptionsToJson(args->options);
    s.notes = r.notes;
    st = WriteSummaryJson(s, args->out_dir + "/summary.json");
    if (!st.ok()) throw CommandError{st.message(), 1};

    const Eigen::Vector3d& b = r.calibration.hard_iron_gauss;
    const Eigen::Vector3d& sb = r.sigma.hard_iron_gauss;
    std::printf("circles: %.1f s to %.1f s (%.2f turns)\n",
                r.circles.t_begin_s - drive.imu.front().t_s,
                r.circles.t_end_s - drive.imu.front().t_s, r.ellipse.heading_sweep_turns);
    std::printf("hard iron (G): %.4f %.4f %.4f  (sigma %.4f %.4f %.4f)\n", b.x(), b.y(), b.z(),
                sb.x(), sb.y(), sb.z());
    std::printf("ellipse: axis ratio %.3f, tilt %.1f deg, field %.4f G, residual %.2f%%\n",
                r.ellipse.semi_minor_gauss / r.ellipse.semi_major_gauss,
                r.ellipse.tilt_rad * 180 / M_PI, r.ellipse.field_gauss,
                100 * r.ellipse.residual_rel);
    std::printf("wrote %s/calibration.json, %s/summary.json\n", args->out_dir.c_str(),
                args->out_dir.c_str());
  });
}

}  // namespace navfuse::apps
