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

Status ComputeSmooth(const Drive& drive, const JobRequest& request, std::unique_ptr<JobRun>* run) {
  return ComputeSmootherJob(drive, request, false, run);
}

Status ComputeCompare(const Drive& drive, const JobRequest& request, std::unique_ptr<JobRun>* run) {
  return ComputeSmootherJob(drive, request, true, run);
}

}  // namespace

Status ComputeJob(const Drive& drive, const JobRequest& request, std::unique_ptr<JobRun>* run) {
  if (request.command == "calibrate") return ComputeCalibrateJob(drive, request, run);
  if (request.command == "filter") return ComputeFilterJob(drive, request, run);
  if (request.command == "smooth") return ComputeSmooth(drive, request, run);
  if (request.command == "compare") return ComputeCompare(drive, request, run);
  return Status::Error("no job named '" + request.command + "'");
}

Status RunCalibrateJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeCalibrateJob, drive, request, out);
}

Status RunFilterJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeFilterJob, drive, request, out);
}

Status RunSmoothJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeSmooth, drive, request, out);
}

Status RunCompareJob(const Drive& drive, const JobRequest& request, JobOutput* out) {
  return ComputeAndWrite(ComputeCompare, drive, request, out);
}

}  // namespace navfuse
