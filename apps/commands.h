// One function per subcommand: each adds its CLI11 subcommand with its options and a callback
// that turns them into library calls. Errors reach the user as one line and a non-zero exit.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/recording.h"
#include "drivers/recording_groups.h"
#include "estimator/jobs/pipeline.h"

namespace navfuse::apps {

void AddInfoCommand(CLI::App& app);
void AddImportCommand(CLI::App& app);
void AddRecordCommand(CLI::App& app);
void AddReplayCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddCalibrateCommand(CLI::App& app);
void AddFilterCommand(CLI::App& app);
void AddSmoothCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddSendCalibrationCommand(CLI::App& app);

// Thrown by a command callback to end the program with `message` on stderr and `code`.
struct CommandError {
  std::string message;
  int code = 1;
};

// The options every command that reads recordings shares.
struct InputFlags {
  std::vector<std::string> paths;
  std::string columns;  // --columns role=name,...
  double text_imu_rate_hz = 40.0;
  std::string date;
  std::vector<std::string> msg_paths;  // --msg-path DIR, repeatable
};
// Adds RECORDING... and the shared reading options to sub.
void AddInputOptions(CLI::App* sub, InputFlags* flags);
// The reading options the flags give; throws CommandError for a bad --columns.
ReadOptions MakeReadOptions(const InputFlags& flags);
// Reads each input alone and groups them into recordings; throws CommandError on failure.
RecordingGroups GroupInputs(const InputFlags& flags);
// Reads the one recording the inputs hold; throws CommandError with the reader's one-line
// message on failure, or with the list of recordings when they hold several.
// steps (may be null) gains "read".
Drive ReadInputs(const InputFlags& flags, StepTimes* steps = nullptr);

// The command line as typed (for reports); main sets it before parsing.
void SetCommandLine(int argc, char** argv);
const std::string& CommandLine();
const std::vector<std::string>& CommandArgs();  // the same, one argument each

// -o/--output and --calibration, shared by calibrate, filter, smooth and compare.
struct JobFlags {
  std::string out_dir;
  std::string calibration_path;
  bool full_rate_csv = false;  // JobRequest::baseline_csv_interval_s = 0 (filter: always)
};
void AddOutputOption(CLI::App* sub, JobFlags* flags);
// --full-rate-csv (smooth, compare): baseline/ at every IMU epoch (filter always writes them so).
void AddFullRateCsvOption(CLI::App* sub, JobFlags* flags);
void AddCalibrationOption(CLI::App* sub, JobFlags* flags, const std::string& what);

// Fills the parts of a JobRequest every job shares (inputs, command line, --calibration).
JobRequest MakeJobRequest(const std::string& command, const InputFlags& input,
                          const JobFlags& flags);
// Runs a job, prints its summary, and turns an error into a CommandError naming the input.
using JobFunction = Status (*)(const Drive&, const JobRequest&, JobOutput*);
void RunJobOrThrow(JobFunction job, const Drive& drive, const JobRequest& request);
// "unknown command 'foo'; commands: info, import, ..." when argv[1] names no subcommand of app,
// "no command given; commands: ..." when there is no argv[1]; "" for a subcommand or an option
// (--help, --version: CLI11's).
std::string UnknownCommandMessage(CLI::App& app, int argc, char** argv);
// The smoother's progress on stderr: one rewritten line on a terminal, else a line each.
void PrintSmootherProgress(const SmootherProgress& p);

}  // namespace navfuse::apps
