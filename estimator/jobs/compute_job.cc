// Which job a request names, and each job as its two halves in turn.
#include "estimator/jobs/job_steps.h"

namespace navfuse {
namespace {

template <class Compute>
Status ComputeAndWrite(Compute compute, const Drive& drive, const JobRequest& request,
                       JobOutput* out) {
  std::unique_ptr<JobRun> run;
  const Status st = compute(drive, request, &run);
  return st.ok() ? run->Write(request, out) : st;
}

// The smoother's jobs to be written later (ComputeJob), and to be written at once (Run*Job).
template <bool compare, bool write_beside>
Status ComputeSmoother(const Drive& drive, const JobRequest& request,
                       std::unique_ptr<JobRun>* run) {
  return ComputeSmootherJob(drive, request, compare, write_beside, run);
}

}  // namespace

Status ComputeJob(const Drive& drive, const JobRequest& request, std::unique_ptr<JobRun>* run) {
  if (request.command == "calibrate") return ComputeCalibrateJob(drive, request, run);
  if (request.command == "filter") return ComputeFilterJob(drive, request, run);
  if (request.command == "smooth") return ComputeSmoother<false, false>(drive, request, run);
  if (request.command == "compare") return ComputeSmoother<true, false>(drive, request, run);
  return Status::Error("no job named '" + request.command + "'");
}

Status RunCalibrateJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeCalibrateJob, drive, request, out);
}

Status RunFilterJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeFilterJob, drive, request, out);
}

Status RunSmoothJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeSmoother<false, true>, drive, request, out);
}

Status RunCompareJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeSmoother<true, true>, drive, request, out);
}

}  // namespace navfuse
