#include "estimator/outputs/provenance.h"

#include "drivers/format.h"

namespace navfuse {

CalibrationProvenance CirclesProvenance(const MagCalibrationResult& r,
                                        const CalibrationVerdict& verdict,
                                        const std::vector<std::string>& inputs) {
  CalibrationProvenance p;
  p.method = "2-D ellipse fit of the levelled field on the circles (lab's form)";
  p.inputs = inputs;
  p.t_begin_s = r.circles.t_begin_s;
  p.t_end_s = r.circles.t_end_s;
  p.samples = static_cast<int>(r.circles.end - r.circles.begin);
  p.field_gauss = r.ellipse.field_gauss;
  p.residual_rms_gauss = r.ellipse.residual_rms_gauss;
  p.heading_sweep_turns = r.ellipse.heading_sweep_turns;
  p.sigma_method = "moving-block bootstrap (" + std::to_string(r.bootstrap_used) + " replicates)";
  p.notes = r.notes;
  p.verdict = VerdictToJson(verdict);
  p.b_z_note = verdict.b_z_note;
  return p;
}

CalibrationProvenance SmootherProvenance(const SmootherResult& r, const Drive& drive,
                                         const std::vector<std::string>& inputs) {
  CalibrationProvenance p;
  p.method = "factor-graph smoother over the whole drive (magnetometer jointly with heading)";
  p.inputs = inputs;
  if (!r.knots.empty()) {
    p.t_begin_s = r.knots.front().t_s;
    p.t_end_s = r.knots.back().t_s;
  }
  p.samples = static_cast<int>(drive.imu.size());
  p.field_gauss = r.horizontal_field_gauss;
  p.sigma_method = r.sigma_method;
  p.notes = r.notes;
  // The smoother holds b_z to a prior: driving tilts too little to move it far.
  p.b_z_note = Printf(
      "from a prior (the dipole model's dip, or the --calibration file's b_z), barely measured "
      "(a car tilts a few degrees): sigma %.0f mG",
      1000 * r.sigma.hard_iron_gauss.z());
  return p;
}

}  // namespace navfuse
