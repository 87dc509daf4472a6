#include <filesystem>

#include "estimator/common/imu_rate.h"
#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/job_report.h"
#include "estimator/outputs/map_tracks.h"
#include "estimator/outputs/report.h"

namespace navfuse {

Status MakeDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(dir + ": cannot create: " + ec.message());
  return Status::Ok();
}

void FileList::Add(const std::string& path) {
  std::error_code ec;
  std::string rel = std::filesystem::relative(path, out_dir_, ec).generic_string();
  files_.push_back(ec || rel.empty() ? path : rel);
}

void FileList::AddAll(const std::vector<std::string>& paths) {
  for (const auto& p : paths) Add(p);
}

void AddBaselineFiles(const std::string& dir, std::vector<std::string>* written) {
  for (const char* f : {"trajectory.csv", "headings.csv", "velocity.csv", "lateral.csv"})
    if (std::filesystem::exists(dir + "/" + f)) written->push_back(dir + "/" + f);
}

nlohmann::json OutputOptionsJson(const JobRequest& request) {
  return {{"baseline_csv_interval_s", request.baseline_csv_interval_s},
          {"tracks_interval_s", kTrackIntervalS}};
}

Summary StartSummary(const std::string& command, const PreparedDrive& prepared,
                     const JobRequest& request, const Calibration& calibration,
                     const Calibration& sigma) {
  Summary s;
  s.command = command;
  s.inputs = Inputs(prepared.drive, request);
  const ImuRate rate = MeasureImuRate(prepared.drive.imu);
  s.imu_rate_hz = rate.hz;
  s.imu_rate_low = rate.low;
  s.imu_rate_note = ImuRateNote(rate);
  s.calibration = calibration;
  s.has_sigma = true;
  s.sigma = sigma;
  s.notes = prepared.notes;
  if (rate.low) s.notes.insert(s.notes.begin(), s.imu_rate_note);
  s.flags = FlagsToJson(prepared.flags);
  return s;
}

void MakeSummary(const Summary& s, JobOutput* out) { out->summary = SummaryToJson(s); }

Status WriteSummary(const StepTimes& steps, const JobRequest& request, FileList* files,
                    JobOutput* out) {
  out->summary["solver"]["steps"] = StepTimesToJson(steps);
  const std::string path = request.out_dir + "/summary.json";
  Status st = WriteJsonFile(out->summary, path);
  if (st.ok()) files->Add(path);
  return st;
}

Status WriteReport(const JobRequest& request, const JobResults& r, const nlohmann::json* comparison,
                   FileList* files, JobOutput* out) {
  ReportRequest rr;
  rr.command = request.command;
  rr.first_input = request.inputs.empty() ? std::string() : request.inputs.front();
  rr.command_line = request.command_line;
  rr.smoother_options = request.smoother_options;
  const std::string path = request.out_dir + "/report.html";
  Status st = WriteReportHtml(BuildJobReport(rr, r, out->summary, comparison), path);
  if (!st.ok()) return st;
  files->Add(path);
  out->report_path = path;
  return Status::Ok();
}

}  // namespace navfuse
