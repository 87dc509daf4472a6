#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/provenance.h"
#include "estimator/outputs/terminal_text.h"

namespace navfuse {

Status RunCalibrateJob(const Drive& input, const JobRequest& request, JobOutput* out) {
  Status st = CheckJobInputs(input, "calibrate");
  if (!st.ok()) return st;
  StepTimes steps = request.steps;
  const PreparedDrive prepared = PrepareDrive(input, &steps);
  const Drive& drive = prepared.drive;
  auto t = StepTimes::Clock::now();
  MagCalibrationResult r;
  st = CalibrateMagnetometer(drive, request.calibration_options, &r);
  if (!st.ok()) return st;
  const CalibrationVerdict verdict = GradeCalibration(r, request.verdict_options);
  steps.Add("circles", t);
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  std::vector<std::string> written;
  st = WriteCalibrationExports(r.calibration, &r.sigma,
                               CirclesProvenance(r, verdict, Inputs(drive, request)),
                               request.out_dir, &written);
  if (!st.ok()) return st;
  files.AddAll(written);

  Summary s = StartSummary("calibrate", prepared, request, r.calibration, r.sigma);
  s.metrics = MagCalibrationMetricsJson(r);
  s.solver = {{"method",
               "direct least-squares ellipse fit (Halir-Flusser), algebraic ellipsoid fit; sigma "
               "by moving-block bootstrap"},
              {"bootstrap_replicates", r.bootstrap_used}};
  s.options = CalibrationOptionsToJson(request.calibration_options, request.verdict_options);
  s.calibration_verdict = VerdictToJson(verdict);
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  MakeSummary(s, out);

  JobResults res;
  res.drive = &drive;
  res.baseline_calibration.have_circles = true;
  res.baseline_calibration.circles = r;
  res.baseline_calibration.verdict = verdict;
  res.baseline_calibration.calibration = r.calibration;
  res.baseline_calibration.sigma = r.sigma;
  res.baseline_calibration.source = "ellipse fit on the circles found in the recording";
  t = StepTimes::Clock::now();
  if (!(st = WriteReport(request, res, nullptr, &files, out)).ok()) return st;
  steps.Add("report", t);
  if (!(st = WriteSummary(steps, request, &files, out)).ok()) return st;
  out->files = files.files();

  const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
  out->text = CalibrateText(r, verdict, t0) +
              ClosingLines(out->summary["flags"], files.files().size(), request.out_dir,
                           " (calibration.json/.yaml, VN-100 script, ArduPilot, PX4, MATLAB)",
                           out->report_path);
  return Status::Ok();
}

}  // namespace navfuse
