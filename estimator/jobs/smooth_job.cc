// smooth and compare: the baseline once (its series are the smoother's initial values, its dead
// reckoning the outages' comparison), the smoother, the GPS-outage re-solve, then the files.
#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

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

double SecondsSince(StepTimes::Clock::time_point t) {
  return std::chrono::duration<double>(StepTimes::Clock::now() - t).count();
}

// A file written on the outage re-solve's thread while the smoother computes its marginals
// (WriteBesideSolve): its status and seconds, for Write to report where it writes the others.
struct EarlyWrite {
  bool done = false;
  Status status;
  double seconds = 0;
};

// The files that depend on the baseline and the re-solve alone, written beside the smoother's
// marginals where the job is written as soon as it is computed (RunSmoothJob, RunCompareJob).
struct BesideSolve {
  std::string out_dir;  // where they went; empty: nowhere (Write writes them)
  EarlyWrite outage;    // outage/trajectory.csv
  EarlyWrite baseline;  // baseline/
};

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
  BesideSolve beside;       // the files written while the smoother finished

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

// outage/trajectory.csv: the re-solve's trajectory.
Status WriteOutageTrajectory(const OutageResult& outage, const std::string& out_dir) {
  Status st = MakeDir(out_dir + "/outage");
  if (!st.ok()) return st;
  return WriteTrajectoryCsv(SmootherTrajectory(outage.solution),
                            out_dir + "/outage/trajectory.csv");
}

// baseline/: the baseline's CSVs.
Status WriteBaselineFiles(const BaselineResult& baseline, const JobRequest& request) {
  const std::string dir = request.out_dir + "/baseline";
  Status st = MakeDir(dir);
  if (!st.ok()) return st;
  return WriteBaselineCsvs(baseline, dir, request.baseline_csv_interval_s);
}

// The re-solve's trajectory (outage_ok: it ran) and the baseline's CSVs into run->beside, on the
// re-solve's thread once the smoother has solved: they need nothing of the smoother's.
void WriteBesideSolve(const JobRequest& request, bool outage_ok, SmootherRun* run) {
  BesideSolve& b = run->beside;
  b.out_dir = request.out_dir;
  const Status dir = MakeDir(request.out_dir);
  const auto write = [&](EarlyWrite* e, const std::function<Status()>& f) {
    const auto t = StepTimes::Clock::now();
    e->status = dir.ok() ? f() : dir;
    e->seconds = SecondsSince(t);
    e->done = true;
  };
  if (outage_ok) write(&b.outage, [&] { return WriteOutageTrajectory(run->outage, b.out_dir); });
  if (run->have_baseline)
    write(&b.baseline, [&] { return WriteBaselineFiles(run->baseline, request); });
}

// The two solves' preparations (PrepareSmootherInput): the outage re-solve's takes the
// smoother's knot increments, the same IMU samples integrated over the same knots.
struct SolveInputs {
  SmootherInput smoother, outage;
  Status outage_status;  // OutageSolveOptions': the drive may be too short for one window
};

SolveInputs PrepareSolveInputs(const Drive& drive, const JobRequest& request) {
  SolveInputs in;
  in.smoother = PrepareSmootherInput(drive, request.smoother_options);
  if (!request.outage_enabled) return in;
  SmootherOptions o;
  in.outage_status = OutageSolveOptions(drive, request.smoother_options, request.outage, &o);
  if (in.outage_status.ok()) in.outage = PrepareSmootherInput(drive, o, &in.smoother);
  return in;
}

// The smoother and the outage re-solve: independent solves of the same drive, so the re-solve
// runs on a thread of its own beside the smoother (a machine's second core). Progress reaches
// request.progress from both, one call at a time, the re-solve's stages named "outage ...".
// write_beside: the re-solve's thread then writes its files (WriteBesideSolve) once the smoother
// has solved.
Status SolveBoth(const Drive& drive, const JobRequest& request, SolveInputs inputs,
                 const SmootherInitialValues& initial, bool write_beside, SmootherRun* run) {
  std::mutex progress_mutex;
  auto progress = [&](const SmootherProgress& p, const char* what) {
    if (!request.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    SmootherProgress q = p;
    q.stage = what + q.stage;
    request.progress(q);
  };
  // true once the smoother has solved: its marginals follow, after which it cannot fail (its
  // "covariance" stage); false: it failed.
  std::promise<bool> solved;
  std::future<bool> solved_future = solved.get_future();
  bool solved_told = false;
  const auto tell_solved = [&](bool ok) {
    if (!solved_told) solved.set_value(ok);
    solved_told = true;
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
      const Status os =
          !inputs.outage_status.ok()
              ? inputs.outage_status
              : EvaluateOutages(
                    drive, std::move(inputs.outage), run->prior.get(), &initial, dr,
                    [&](const SmootherProgress& p) { progress(p, "outage "); }, &run->outage);
      outage_s = SecondsSince(start);
      if (write_beside && solved_future.get()) WriteBesideSolve(request, os.ok(), run);
      return os;
    });
  }
  const Status st = RunSmoother(
      std::move(inputs.smoother), run->prior.get(), &initial,
      [&](const SmootherProgress& p) {
        if (p.stage == "covariance") tell_solved(true);
        progress(p, "");
      },
      &run->smoother);
  tell_solved(st.ok());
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
// error only when the smoother fails. The solves' preparations (PrepareSolveInputs) need no
// initial values: they run beside the circles and the baseline.
Status Solve(const Drive& input, const JobRequest& request, bool write_beside, SmootherRun* run) {
  StepTimes& steps = run->steps;
  run->prepared = PrepareDrive(input, &steps);
  const Drive& drive = run->prepared.drive;
  std::future<SolveInputs> inputs =
      std::async(std::launch::async, [&] { return PrepareSolveInputs(drive, request); });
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
  return SolveBoth(drive, request, inputs.get(), initial, write_beside, run);
}

// trajectory.csv (and outage/), the calibration exports of the smoother's estimate (and of the
// circles in circles/), the baseline's CSVs in baseline/, the map tracks.
Status WriteSmootherFiles(const SmootherRun& run, const JobRequest& request, FileList* files,
                          StepTimes* steps) {
  const SmootherResult& sm = run.smoother;
  Status st = MakeDir(request.out_dir);
  if (!st.ok()) return st;
  // The files written beside the solve count where they are listed, with their seconds.
  const bool beside = run.beside.out_dir == request.out_dir;
  double beside_s = 0;
  const auto written_or_write = [&](const EarlyWrite& e, const std::function<Status()>& write) {
    if (!beside || !e.done) return write();
    beside_s += e.seconds;
    return e.status;
  };
  auto t = StepTimes::Clock::now();
  std::string path = request.out_dir + "/trajectory.csv";
  if (!(st = WriteTrajectoryCsv(SmootherTrajectory(sm), path)).ok()) return st;
  files->Add(path);
  if (run.have_outage) {
    st = written_or_write(run.beside.outage,
                          [&] { return WriteOutageTrajectory(run.outage, request.out_dir); });
    if (!st.ok()) return st;
    files->Add(request.out_dir + "/outage/trajectory.csv");
  }
  steps->Add("write.trajectory", SecondsSince(t) + beside_s);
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
  beside_s = 0;
  if (run.have_baseline) {
    st = written_or_write(run.beside.baseline,
                          [&] { return WriteBaselineFiles(run.baseline, request); });
    if (!st.ok()) return st;
    AddBaselineFiles(request.out_dir + "/baseline", &written);
  }
  steps->Add("write.baseline", SecondsSince(t) + beside_s);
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

// The summary first; then the report, which reads only the results and the summary, is built
// and written on a thread of its own beside the other files; summary.json last, with the steps.
Status SmootherRun::Write(const JobRequest& request, JobOutput* out) const {
  StepTimes steps = this->steps;
  Status st = MakeDir(request.out_dir);
  if (!st.ok()) return st;
  auto t = StepTimes::Clock::now();
  const Summary s = SmootherSummary(*this, request, compare);
  const nlohmann::json& comparison = s.metrics["comparison"];
  MakeSmootherSummary(*this, s, request, out);
  steps.Add("summary", t);
  FileList report_files(request.out_dir);
  double report_s = 0;
  std::future<Status> report = std::async(std::launch::async, [&] {
    const auto start = StepTimes::Clock::now();
    const Status rs = WriteReport(request, Results(), &comparison, &report_files, out);
    report_s = SecondsSince(start);
    return rs;
  });
  FileList files(request.out_dir);
  st = WriteSmootherFiles(*this, request, &files, &steps);
  const Status report_status = report.get();
  if (!st.ok()) return st;
  if (!report_status.ok()) return report_status;
  steps.Add("report", report_s);
  files.Add(out->report_path);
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
                          bool write_beside, std::unique_ptr<JobRun>* out) {
  Status st = CheckJobInputs(input, compare ? "compare" : "smooth");
  if (!st.ok()) return st;
  auto run = std::make_unique<SmootherRun>();
  run->compare = compare;
  run->steps = request.steps;
  st = Solve(input, request, write_beside, run.get());
  if (!st.ok()) return st;
  *out = std::move(run);
  return Status::Ok();
}

}  // namespace navfuse
