#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/comparison.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/map_tracks.h"
#include "estimator/outputs/terminal_text.h"

namespace navfuse {
namespace {

class FilterRun : public JobRun {
 public:
  PreparedDrive prepared;
  BaselineCalibration baseline_calibration;
  BaselineResult result;
  StepTimes steps;

  nlohmann::json SummaryJson(const JobRequest& request) const override {
    JobOutput out;
    MakeSummary(MakeFilterSummary(request), &out);
    out.summary["solver"]["steps"] = StepTimesToJson(steps);
    return out.summary;
  }
  std::vector<std::pair<std::string, Trajectory>> Trajectories(
      const JobRequest& request) const override {
    return {{"trajectory.csv", BaselineTrajectory(result, request.baseline_csv_interval_s)}};
  }
  Status Write(const JobRequest& request, JobOutput* out) const override;

 private:
  JobResults Results() const {
    JobResults res;
    res.drive = &prepared.drive;
    res.baseline_calibration = baseline_calibration;
    res.baseline = &result;
    return res;
  }
  Summary MakeFilterSummary(const JobRequest& request) const;
};

Summary FilterRun::MakeFilterSummary(const JobRequest& request) const {
  const BaselineResult& r = result;
  Summary s = StartSummary("filter", prepared, request, r.calibration, r.sigma);
  s.metrics = BaselineMetricsJson(r);
  s.solver = {{"method", "complementary filter (causal, first order)"},
              {"calibration_source", baseline_calibration.source}};
  s.options = FilterOptionsToJson(request.filter_options);
  s.options["outputs"] = OutputOptionsJson(request);
  s.notes.insert(s.notes.end(), r.notes.begin(), r.notes.end());
  s.notes.push_back("calibration: " + baseline_calibration.source);
  return s;
}

Status FilterRun::Write(const JobRequest& request, JobOutput* out) const {
  StepTimes steps = this->steps;
  const BaselineResult& r = result;
  const JobResults res = Results();
  Status st;
  if (!(st = MakeDir(request.out_dir)).ok()) return st;
  FileList files(request.out_dir);
  auto t = StepTimes::Clock::now();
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
  const Summary s = MakeFilterSummary(request);
  MakeSummary(s, out);
  const nlohmann::json comparison =
      ComparisonJson(s.metrics, res.baseline_calibration.have_circles || request.calibration);
  steps.Add("summary", t);
  t = StepTimes::Clock::now();
  if (!(st = WriteReport(request, res, &comparison, &files, out)).ok()) return st;
  steps.Add("report", t);
  if (!(st = WriteSummary(steps, request, &files, out)).ok()) return st;
  out->files = files.files();
  out->text = FilterText(r) + ClosingLines(out->summary, files.files().size(), request.out_dir, "",
                                           out->report_path);
  return Status::Ok();
}

}  // namespace

Status ComputeFilterJob(const Drive& input, const JobRequest& request,
                        std::unique_ptr<JobRun>* out) {
  Status st = CheckJobInputs(input, "filter");
  if (!st.ok()) return st;
  auto run = std::make_unique<FilterRun>();
  run->steps = request.steps;
  run->prepared = PrepareDrive(input, &run->steps);
  const Drive& drive = run->prepared.drive;
  auto t = StepTimes::Clock::now();
  run->baseline_calibration = ChooseCalibration(drive, request);
  run->steps.Add("circles", t);
  t = StepTimes::Clock::now();
  st = RunBaseline(drive, run->baseline_calibration.calibration, request.filter_options,
                   &run->result);
  if (!st.ok()) return st;
  run->steps.Add("baseline", t);
  *out = std::move(run);
  return Status::Ok();
}

}  // namespace navfuse
