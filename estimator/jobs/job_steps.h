// The steps every job shares (internal to estimator/jobs): the drive prepared once, the
// magnetometer calibration the baseline runs with, and writing into the output folder.
#pragma once

#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/readers.h"
#include "drivers/status.h"
#include "estimator/jobs/pipeline.h"
#include "estimator/outputs/job_results.h"
#include "estimator/outputs/summary.h"
#include "estimator/screening/screening.h"

namespace navfuse {

// The drive as every estimator of a job sees it.
struct PreparedDrive {
  Drive drive;                     // screened, the longitudes mended where the track is mirrored
  std::vector<DataFlag> flags;     // what screening found
  HandednessResult handedness;     // the GPS track against the gyro's turns
  std::vector<std::string> notes;  // for summary.json notes
};

// Screening (estimator/screening/screening.h) cleans what it can and flags it; then the GPS
// track's handedness is checked once (estimator/screening/handedness.h) and a mirrored track
// mended before anything uses the fixes.
// steps gains "prepare_drive".
PreparedDrive PrepareDrive(const Drive& input, StepTimes* steps);

// What the job (its command name) needs from the recording: calibrate the IMU's samples,
// filter, smooth and compare both IMU samples and GPS fixes. The error says what the recording
// holds instead and what to do.
Status CheckJobInputs(const Drive& drive, const std::string& command);

// The file the user gave, else the circles found in the drive, else none.
BaselineCalibration ChooseCalibration(const Drive& drive, const JobRequest& request);

// A Calibration with every sigma zero (a file without sigma).
Calibration ZeroSigma();

// The files the recording was read from, else the paths as given.
std::vector<std::string> Inputs(const Drive& drive, const JobRequest& request);

Status MakeDir(const std::string& dir);

// Paths written, relative to out_dir.
class FileList {
 public:
  explicit FileList(std::string out_dir) : out_dir_(std::move(out_dir)) {}
  void Add(const std::string& path);
  void AddAll(const std::vector<std::string>& paths);
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::string out_dir_;
  std::vector<std::string> files_;
};

// The baseline's CSVs (WriteBaselineCsvs) that exist in dir, appended to written.
void AddBaselineFiles(const std::string& dir, std::vector<std::string>* written);

// summary.json options.outputs: the s between the rows of the baseline's CSVs and of the map
// tracks (0: every epoch).
nlohmann::json OutputOptionsJson(const JobRequest& request);

// The fields every job's summary.json starts with: command, inputs, the calibration with sigma,
// the preparation's notes and the data flags.
Summary StartSummary(const std::string& command, const PreparedDrive& prepared,
                     const JobRequest& request, const Calibration& calibration,
                     const Calibration& sigma);

// out->summary from s: what the report shows and summary.json will hold.
void MakeSummary(const Summary& s, JobOutput* out);

// out->summary's solver.steps from steps, then summary.json into request.out_dir (written last,
// so that the steps include the report's).
Status WriteSummary(const StepTimes& steps, const JobRequest& request, FileList* files,
                    JobOutput* out);

// report.html into request.out_dir from the results and out->summary; out->report_path set.
Status WriteReport(const JobRequest& request, const JobResults& r, const nlohmann::json* comparison,
                   FileList* files, JobOutput* out);

// The halves of ComputeJob (pipeline.h), one per job file.
Status ComputeCalibrateJob(const Drive& input, const JobRequest& request,
                           std::unique_ptr<JobRun>* run);
Status ComputeFilterJob(const Drive& input, const JobRequest& request,
                        std::unique_ptr<JobRun>* run);
// compare: the summary says "compare" (the files are those of smooth, with circles/).
// write_beside: the job is written into request.out_dir as soon as it is computed, so the files
// that need nothing of the smoother (outage/trajectory.csv, baseline/) are written on the
// re-solve's thread while the smoother computes its marginals; Write lists them, with their
// seconds and errors, where it writes the others.
Status ComputeSmootherJob(const Drive& input, const JobRequest& request, bool compare,
                          bool write_beside, std::unique_ptr<JobRun>* run);

}  // namespace navfuse
