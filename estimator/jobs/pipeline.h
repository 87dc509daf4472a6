// The jobs behind calibrate, filter, smooth and compare: run the estimators on a Drive and write
// everything a user takes away into one output folder. The commands in apps/ only parse
// arguments, read the recordings and print JobOutput::text. Each job is one file here
// (calibrate_job.cc, filter_job.cc, smooth_job.cc) over the steps they share (job_steps.h); what
// they write is shaped in estimator/outputs/.
//
// What each job writes into out_dir:
//
//   calibrate  calibration.json/.yaml, vn100_mag_compensation.txt, ardupilot.param, px4.params,
//              magcal.m (the circles' calibration), summary.json, report.html
//   filter     trajectory.csv (filter heading, dead-reckoned track), headings.csv, velocity.csv,
//              lateral.csv (at JobRequest::baseline_csv_interval_s), gps.csv, tracks.{geojson,
//              kml,gpx,csv} (GPS, dead reckoning; at kTrackIntervalS), summary.json, report.html
//   smooth     trajectory.csv (smoother, with sigma), outage/trajectory.csv, the calibration
//              exports of the smoother's estimate, tracks.* (GPS, dead reckoning, smoother),
//              baseline/ (the filter's files), summary.json, report.html
//   compare    as smooth, plus circles/ (the calibration exports of the circles found in the
//              drive, when no --calibration was given); summary.json "metrics.comparison" holds
//              the side-by-side table that is printed and shown in the report
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/classical/baseline.h"
#include "estimator/classical/calibration_verdict.h"
#include "estimator/classical/mag_calibration.h"
#include "estimator/common/calibration.h"
#include "estimator/common/step_times.h"
#include "estimator/common/trajectory.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {

// A calibration read from a file the user gave (calibration.json, a summary.json, or the VN-100
// script that calibrate exports).
struct CalibrationFile {
  std::string path;
  Calibration calibration;
  Calibration sigma;  // zero where the file has none
};
// Reads calibration.json, calibration.yaml, summary.json or vn100_mag_compensation.txt (its
// register-23 values: soft and hard iron, every other field at Calibration's defaults); errors
// are one line naming the file and the formats accepted.
Status ReadCalibrationFile(const std::string& path, CalibrationFile* out);

struct JobRequest {
  std::string command;              // "calibrate", "filter", "smooth", "compare"
  std::vector<std::string> inputs;  // the recordings as given
  std::string command_line;         // shown in the report
  std::string out_dir;
  std::optional<CalibrationFile> calibration;  // --calibration; none: circles in the drive
  CalibrationOptions calibration_options;
  VerdictOptions verdict_options;  // grading the circles' calibration
  FilterOptions filter_options;
  SmootherOptions smoother_options;
  bool outage_enabled = true;  // smooth/compare: the GPS-outage re-solve
  OutageOptions outage;
  std::string outage_text = "60:180";  // as given, for summary.json options
  // s between the rows of the baseline's per-IMU-epoch CSVs (filter's trajectory, headings,
  // velocity and lateral.csv; baseline/ of smooth and compare): each row the epoch nearest to
  // its tick, never an average. 0.2 s (5 Hz) keeps an hour's drive at an eighth of the 70 MB
  // the VN-100's 40 Hz takes; 0: every epoch (--full-rate-csv; the command sets 0 for filter,
  // whose trajectory.csv DESIGN.md has at every IMU epoch).
  double baseline_csv_interval_s = 0.2;
  SmootherProgressCallback progress;  // may be empty
  StepTimes steps;  // what ran before the job (reading the recordings): summary.json solver.steps
};

struct JobOutput {
  std::vector<std::string> files;  // written, relative to out_dir
  std::string text;                // the terminal summary (ends with the report's path)
  std::string report_path;         // empty when no report was written
  nlohmann::json summary;          // what summary.json holds
};

// "60:180" -> length 60 s, period 180 s; "off"/"none"/"0" -> *enabled = false.
bool ParseOutageSpec(const std::string& text, OutageOptions* outage, bool* enabled);

// Each job: an error Status (message without the file name; the caller adds it) when the data
// cannot give the result, else everything above written and *out filled.
Status RunCalibrateJob(const Drive& drive, const JobRequest& request, JobOutput* out);
Status RunFilterJob(const Drive& drive, const JobRequest& request, JobOutput* out);
Status RunSmoothJob(const Drive& drive, const JobRequest& request, JobOutput* out);
Status RunCompareJob(const Drive& drive, const JobRequest& request, JobOutput* out);

// A job in two halves, for callers that keep the results in memory (the Python module in
// python/): ComputeJob runs the estimators of request.command, Write then writes exactly what
// Run*Job writes (Run*Job is the two in turn). The request given to SummaryJson, Trajectories and
// Write is the one computed with; only its out_dir may differ.
class JobRun {
 public:
  virtual ~JobRun() = default;
  // What summary.json will hold; solver.steps holds the steps run so far.
  virtual nlohmann::json SummaryJson(const JobRequest& request) const = 0;
  // The trajectory.csv files the job writes, by path relative to out_dir (calibrate: none).
  virtual std::vector<std::pair<std::string, Trajectory>> Trajectories(
      const JobRequest& request) const = 0;
  virtual Status Write(const JobRequest& request, JobOutput* out) const = 0;
};
// An error Status as Run*Job returns it, else *run filled.
Status ComputeJob(const Drive& drive, const JobRequest& request, std::unique_ptr<JobRun>* run);

}  // namespace navfuse
