#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/comparison.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/map_tracks.h"
#include "estimator/outputs/terminal_text.h"

namespace navfuse {

Status RunFilterJob(const Drive& input, const JobRequest& request, JobOutput* out) {
  Status st = CheckJobInputs(input, "filter");
  if (!st.ok()) return st;
  StepTimes steps = request.steps;
  const PreparedDrive prepared = PrepareDrive(input, &steps);
  const Drive& drive = prepared.drive;
  auto t = StepTimes::Clock::now();
  JobResults res;
  res.drive = &drive;
  res.baseline_calibration = ChooseCalibration(drive, request);
  steps.Add("circles", t);
  t = StepTimes::Clock::now();
  BaselineResult r;
  st = RunBaseline(drive, res.baseline_calibration.calibration, request.filter_options, &r);
  if (!st.ok()) return st;
  res.baseline = &r;
  steps.Add("baseline", t);
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  t = StepTimes::Clock::now();
  if (!(st = WriteBaselineCsvs(r, request.out_dir, request.baseline_csv_interval_s)).ok())
    return st;
  std::vector<std::string> written;
  AddBaselineFiles(request.out_dir, &written);
  steps.Add("write.baseline", t);
  t = StepTimes::Clock::now();
  if (!(st = WriteTrackExports(JobTracks(res), request.out_dir, &written)).ok()) return st;
  files.AddAll(written);
  steps.Add("write.tracks", t);
  t = StepTimes::Clock::now();

  Summary s = StartSummary("filter", prepared, request, r.calibration, r.sigma);
  s.metrics = BaselineMetricsJson(r);
  s.solver = {{"method", "complementary filter (causal, first order)"},
              {"calibration_source", res.baseline_calibration.source}};
  s.options = FilterOptionsToJson(request.filter_options);
  s.options["outputs"] = OutputOptionsJson(request);
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  s.notes.push_back("calibration: " + res.baseline_calibration.source);
  MakeSummary(s, out);
  const nlohmann::json comparison =
      ComparisonJson(s.metrics, res.baseline_calibration.have_circles || request.calibration);
  steps.Add("summary", t);
  t = StepTimes::Clock::now();
  if (!(st = WriteReport(request, res, &comparison, &files, out)).ok()) return st;
  steps.Add("report", t);
  if (!(st = WriteSummary(steps, request, &files, out)).ok()) return st;
  out->files = files.files();
  out->text = FilterText(r) + ClosingLines(out->summary["flags"], files.files().size(),
                                           request.out_dir, "", out->report_path);
  return Status::Ok();
}

}  // namespace navfuse
