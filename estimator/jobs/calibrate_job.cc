#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/provenance.h"
#include "estimator/outputs/terminal_text.h"

namespace navfuse {
namespace {

class CalibrateRun : public JobRun {
 public:
  PreparedDrive prepared;
  MagCalibrationResult result;
  CalibrationVerdict verdict;
  StepTimes steps;

  nlohmann::json SummaryJson(const JobRequest& request) const override {
    JobOutput out;
    MakeSummary(MakeCalibrateSummary(request), &out);
    out.summary["solver"]["steps"] = StepTimesToJson(steps);
    return out.summary;
  }
  std::vector<std::pair<std::string, Trajectory>> Trajectories(const JobRequest&) const override {
    return {};
  }
  Status Write(const JobRequest& request, JobOutput* out) const override;

 private:
  Summary MakeCalibrateSummary(const JobRequest& request) const;
};

Summary CalibrateRun::MakeCalibrateSummary(const JobRequest& request) const {
  const MagCalibrationResult& r = result;
  Summary s = StartSummary("calibrate", prepared, request, r.calibration, r.sigma);
  s.metrics = MagCalibrationMetricsJson(r);
  s.solver = {{"method",
               "direct least-squares ellipse fit (Halir-Flusser), algebraic ellipsoid fit; sigma "
               "by moving-block bootstrap"},
              {"bootstrap_replicates", r.bootstrap_used}};
  s.options = CalibrationOptionsToJson(request.calibration_options, request.verdict_options);
  s.calibration_verdict = VerdictToJson(verdict);
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  return s;
}

Status CalibrateRun::Write(const JobRequest& request, JobOutput* out) const {
  StepTimes steps = this->steps;
  const Drive& drive = prepared.drive;
  const MagCalibrationResult& r = result;
  Status st;
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  std::vector<std::string> written;
  st = WriteCalibrationExports(r.calibration, &r.sigma,
                               CirclesProvenance(r, verdict, Inputs(drive, request)),
                               request.out_dir, &written);
  if (!st.ok()) return st;
  files.AddAll(written);
  MakeSummary(MakeCalibrateSummary(request), out);

  JobResults res;
  res.drive = &drive;
  res.baseline_calibration.have_circles = true;
  res.baseline_calibration.circles = r;
  res.baseline_calibration.verdict = verdict;
  res.baseline_calibration.calibration = r.calibration;
  res.baseline_calibration.sigma = r.sigma;
  res.baseline_calibration.source = "ellipse fit on the circles found in the recording";
  auto t = StepTimes::Clock::now();
  if (!(st = WriteReport(request, res, nullptr, &files, out)).ok()) return st;
  steps.Add("report", t);
  if (!(st = WriteSummary(steps, request, &files, out)).ok()) return st;
  out->files = files.files();

  const double t0 = drive.imu.empty() ? 0.0 : drive.imu.front().t_s;
  out->text = CalibrateText(r, verdict, t0) +
              ClosingLines(out->summary, files.files().size(), request.out_dir,
                           " (calibration.json/.yaml, VN-100 script, ArduPilot, PX4, MATLAB)",
                           out->report_path);
  return Status::Ok();
}

}  // namespace

Status ComputeCalibrateJob(const Drive& input, const JobRequest& request,
                           std::unique_ptr<JobRun>* out) {
  Status st = CheckJobInputs(input, "calibrate");
  if (!st.ok()) return st;
  auto run = std::make_unique<CalibrateRun>();
  run->steps = request.steps;
  run->prepared = PrepareDrive(input, &run->steps);
  const auto t = StepTimes::Clock::now();
  st = CalibrateMagnetometer(run->prepared.drive, request.calibration_options, &run->result);
  if (!st.ok()) return st;
  run->verdict = GradeCalibration(run->result, request.verdict_options);
  run->steps.Add("circles", t);
  *out = std::move(run);
  return Status::Ok();
}

}  // namespace navfuse
