// smooth and compare: the baseline once (its series are the smoother's initial values, its dead
// reckoning the outages' comparison), the smoother, the GPS-outage re-solve, then the files.
#include <future>
#include <memory>
#include <mutex>

#include "estimator/jobs/initial_values.h"
#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/comparison.h"
#include "estimator/outputs/export_choice.h"
#include "estimator/outputs/exports.h"
#include "estimator/outputs/map_tracks.h"
#include "estimator/outputs/provenance.h"
#include "estimator/outputs/smoother_metrics.h"
#include "estimator/outputs/terminal_text.h"

namespace navfuse {
namespace {

// Everything the two jobs compute, owned here; Results() points into it.
struct SmootherRun : public JobRun {
  bool compare = false;
  PreparedDrive prepared;
  BaselineCalibration baseline_calibration;
  std::unique_ptr<SmootherPrior> prior;  // the --calibration file, else none
  BaselineResult baseline;
  bool have_baseline = false;
  SmootherResult smoother;
  OutageResult outage;
  bool have_outage = false;
  std::string outage_note;  // why the outage re-solve was skipped, else empty
  StepTimes steps;          // the job's, for summary.json solver.steps

  JobResults Results() const {
    JobResults r;
    r.drive = &prepared.drive;
    r.baseline_calibration = baseline_calibration;
    r.baseline = have_baseline ? &baseline : nullptr;
    r.smoother = &smoother;
    r.outage = have_outage ? &outage : nullptr;
    return r;
  }
  // The exports' choice: b_z from the circles or the --calibration file.
  ExportChoice Exports(const JobRequest& request) const;
  nlohmann::json SummaryJson(const JobRequest& request) const override;
  std::vector<std::pair<std::string, Trajectory>> Trajectories(
      const JobRequest& request) const override;
  Status Write(const JobRequest& request, JobOutput* out) const override;
};

// The smoother and the outage re-solve: independent solves of the same drive, so the re-solve
// runs on a thread of its own beside the smoother (a machine's second core). Progress reaches
// request.progress from both, one call at a time, the re-solve's stages named "outage ...".
Status SolveBoth(const Drive& drive, const JobRequest& request,
                 const SmootherInitialValues& initial, SmootherRun* run) {
  std::mutex progress_mutex;
  auto progress = [&](const SmootherProgress& p, const char* what) {
    if (!request.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    SmootherProgress q = p;
    q.stage = what + q.stage;
    request.progress(q);
  };
  const auto t = StepTimes::Clock::now();
  std::future<Status> outage;
  double outage_s = 0;
  if (request.outage_enabled) {
    DeadReckoningTrack dr;
    if (run->have_baseline) {
      dr.t_s = run->baseline.series.t_s;
      dr.east_m = run->baseline.series.dr_east_m;
      dr.north_m = run->baseline.series.dr_north_m;
    }
    outage = std::async(std::launch::async, [&, dr = std::move(dr)]() {
      const auto start = StepTimes::Clock::now();
      const Status os = EvaluateOutages(
          drive, request.smoother_options, run->prior.get(), &initial, request.outage, dr,
          [&](const SmootherProgress& p) { progress(p, "outage "); }, &run->outage);
      outage_s = std::chrono::duration<double>(StepTimes::Clock::now() - start).count();
      return os;
    });
  }
  const Status st = RunSmoother(
      drive, request.smoother_options, run->prior.get(), &initial,
      [&](const SmootherProgress& p) { progress(p, ""); }, &run->smoother);
  const auto t_smoother = StepTimes::Clock::now();
  if (outage.valid()) {
    const Status os = outage.get();
    run->have_outage = os.ok();
    if (!os.ok()) run->outage_note = "outage evaluation skipped: " + os.message();
  }
  run->steps.Add("solve", t);
  run->steps.Add("solve.smoother", std::chrono::duration<double>(t_smoother - t).count());
  run->steps.AddAll("solve.smoother", run->smoother.steps);
  if (request.outage_enabled) {
    run->steps.Add("solve.outage", outage_s);
    run->steps.AddAll("solve.outage", run->outage.solution.steps);
  }
  return st;
}

// The drive prepared, the baseline with the chosen calibration and the user's filter options,
// the smoother from the baseline's initial values, and the outage re-solve when asked for. An
// error only when the smoother fails.
Status Solve(const Drive& input, const JobRequest& request, SmootherRun* run) {
  StepTimes& steps = run->steps;
  run->prepared = PrepareDrive(input, &steps);
  const Drive& drive = run->prepared.drive;
  auto t = StepTimes::Clock::now();
  run->baseline_calibration = ChooseCalibration(drive, request);
  steps.Add("circles", t);
  t = StepTimes::Clock::now();
  if (request.calibration) {
    run->prior = std::make_unique<SmootherPrior>();
    run->prior->calibration = request.calibration->calibration;
    run->prior->sigma = request.calibration->sigma;
  }
  const Status baseline_status = RunBaseline(drive, run->baseline_calibration.calibration,
                                             request.filter_options, &run->baseline);
  run->have_baseline = baseline_status.ok();
  const SmootherInitialValues initial = InitialValuesFromBaseline(run->baseline, baseline_status);
  steps.Add("baseline", t);
  return SolveBoth(drive, request, initial, run);
}

// trajectory.csv (and outage/), the calibration exports of the smoother's estimate (and of the
// circles in circles/), the baseline's CSVs in baseline/, the map tracks.
Status WriteSmootherFiles(const SmootherRun& run, const JobRequest& request, FileList* files,
                          StepTimes* steps) {
  const SmootherResult& sm = run.smoother;
  Status st = MakeDir(request.out_dir);
  if (!st.ok()) return st;
  auto t = StepTimes::Clock::now();
  std::string path = request.out_dir + "/trajectory.csv";
  if (!(st = WriteTrajectoryCsv(SmootherTrajectory(sm), path)).ok()) return st;
  files->Add(path);
  if (run.have_outage) {
    if (!(st = MakeDir(request.out_dir + "/outage")).ok()) return st;
    path = request.out_dir + "/outage/trajectory.csv";
    if (!(st = WriteTrajectoryCsv(SmootherTrajectory(run.outage.solution), path)).ok()) return st;
    files->Add(path);
  }
  steps->Add("write.trajectory", t);
  t = StepTimes::Clock::now();
  const std::vector<std::string> inputs = Inputs(run.prepared.drive, request);
  std::vector<std::string> written;
  st = WriteCalibrationExports(sm.calibration, &sm.sigma,
                               SmootherProvenance(sm, run.prepared.drive, inputs), request.out_dir,
                               &written);
  if (!st.ok()) return st;
  const BaselineCalibration& c = run.baseline_calibration;
  if (c.have_circles) {
    const std::string dir = request.out_dir + "/circles";
    if (!(st = MakeDir(dir)).ok()) return st;
    st = WriteCalibrationExports(c.calibration, &c.sigma,
                                 CirclesProvenance(c.circles, c.verdict, inputs), dir, &written);
    if (!st.ok()) return st;
  }
  steps->Add("write.calibration", t);
  t = StepTimes::Clock::now();
  if (run.have_baseline) {
    const std::string dir = request.out_dir + "/baseline";
    if (!(st = MakeDir(dir)).ok()) return st;
    if (!(st = WriteBaselineCsvs(run.baseline, dir, request.baseline_csv_interval_s)).ok())
      return st;
    AddBaselineFiles(dir, &written);
  }
  steps->Add("write.baseline", t);
  t = StepTimes::Clock::now();
  if (!(st = WriteTrackExports(JobTracks(run.Results()), request.out_dir, &written)).ok())
    return st;
  steps->Add("write.tracks", t);
  files->AddAll(written);
  return Status::Ok();
}

// summary.json: the smoother's estimate, its metrics next to the baseline's with the comparison
// table in metrics.comparison, the solver, every option, the notes.
Summary SmootherSummary(const SmootherRun& run, const JobRequest& request, bool compare) {
  const SmootherResult& sm = run.smoother;
  Summary s =
      StartSummary(compare ? "compare" : "smooth", run.prepared, request, sm.calibration, sm.sigma);
  const JobResults r = run.Results();
  s.metrics = SmootherMetrics(sm, r.baseline, r.outage, request.filter_options.min_course_speed_m_s,
                              request.outage);
  s.metrics["comparison"] =
      ComparisonJson(s.metrics, run.baseline_calibration.have_circles || request.calibration);
  const std::string& source = run.baseline_calibration.source;
  s.solver =
      SmootherSolverJson(sm, request.smoother_options,
                         request.calibration ? request.calibration->path
                                             : "none (" + source + " used by the baseline only)");
  s.options = {{"smoother", SmootherOptionsToJson(request.smoother_options)},
               {"filter", FilterOptionsToJson(request.filter_options)},
               {"calibration",
                CalibrationOptionsToJson(request.calibration_options, request.verdict_options)},
               {"outage", request.outage_enabled ? request.outage_text : "off"},
               {"outputs", OutputOptionsJson(request)}};
  if (!run.outage_note.empty()) s.notes.push_back(run.outage_note);
  s.notes.insert(s.notes.end(), sm.notes.begin(), sm.notes.end());
  if (run.have_baseline)
    for (const std::string& n : run.baseline.notes) s.notes.push_back("baseline: " + n);
  s.notes.push_back("baseline calibration: " + source);
  if (run.baseline_calibration.have_circles)
    s.calibration_verdict = VerdictToJson(run.baseline_calibration.verdict);
  return s;
}

ExportChoice SmootherRun::Exports(const JobRequest& request) const {
  return {baseline_calibration.have_circles,
          request.calibration ? request.calibration->path : std::string()};
}

// summary.json as MakeSummary makes it, with the exports and what they hold.
void MakeSmootherSummary(const SmootherRun& run, const Summary& s, const JobRequest& request,
                         JobOutput* out) {
  MakeSummary(s, out);
  const ExportChoice exports = run.Exports(request);
  out->summary["exports"] = ExportsJson(exports);
  out->summary["exports_note"] = ExportsNote(exports);
}

nlohmann::json SmootherRun::SummaryJson(const JobRequest& request) const {
  JobOutput out;
  MakeSmootherSummary(*this, SmootherSummary(*this, request, compare), request, &out);
  out.summary["solver"]["steps"] = StepTimesToJson(steps);
  return out.summary;
}

std::vector<std::pair<std::string, Trajectory>> SmootherRun::Trajectories(
    const JobRequest& request) const {
  std::vector<std::pair<std::string, Trajectory>> t;
  t.emplace_back("trajectory.csv", SmootherTrajectory(smoother));
  if (have_outage) t.emplace_back("outage/trajectory.csv", SmootherTrajectory(outage.solution));
  if (have_baseline)
    t.emplace_back("baseline/trajectory.csv",
                   BaselineTrajectory(baseline, request.baseline_csv_interval_s));
  return t;
}

Status SmootherRun::Write(const JobRequest& request, JobOutput* out) const {
  StepTimes steps = this->steps;
  FileList files(request.out_dir);
  Status st;
  if (!(st = WriteSmootherFiles(*this, request, &files, &steps)).ok()) return st;
  auto t = StepTimes::Clock::now();
  const Summary s = SmootherSummary(*this, request, compare);
  const nlohmann::json& comparison = s.metrics["comparison"];
  MakeSmootherSummary(*this, s, request, out);
  steps.Add("summary", t);
  t = StepTimes::Clock::now();
  if (!(st = WriteReport(request, Results(), &comparison, &files, out)).ok()) return st;
  steps.Add("report", t);
  if (!(st = WriteSummary(steps, request, &files, out)).ok()) return st;
  out->files = files.files();
  out->text =
      SmootherText(smoother, compare, comparison, s.metrics, have_outage ? &outage : nullptr,
                   request.outage) +
      ExportsLine(Exports(request)) +
      ClosingLines(out->summary, files.files().size(), request.out_dir, "", out->report_path);
  return Status::Ok();
}

}  // namespace

Status ComputeSmootherJob(const Drive& input, const JobRequest& request, bool compare,
                          std::unique_ptr<JobRun>* out) {
  Status st = CheckJobInputs(input, compare ? "compare" : "smooth");
  if (!st.ok()) return st;
  auto run = std::make_unique<SmootherRun>();
  run->compare = compare;
  run->steps = request.steps;
  st = Solve(input, request, run.get());
  if (!st.ok()) return st;
  *out = std::move(run);
  return Status::Ok();
}

}  // namespace navfuse
