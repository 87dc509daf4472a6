#include <unistd.h>

#include <cstdio>

#include "apps/commands.h"
#include "drivers/recording.h"

namespace navfuse::apps {

void AddInputOptions(CLI::App* sub, InputFlags* flags) {
  sub->add_option("RECORDING", flags->paths,
                  "recordings: drive logs, NMEA/VN-100 text, CSV, ROS 1/2 bags, .mat, or folders")
      ->required();
  sub->add_option("--columns", flags->columns,
                  "CSV columns by hand for an unknown dialect, e.g. "
                  "'t=time,gyro_x=wx,gyro_y=wy,gyro_z=wz,accel_x=ax,...'; mag_unit=tesla|gauss");
  sub->add_option("--text-imu-rate", flags->text_imu_rate_hz,
                  "VN-100 text with no timestamps: the output rate to assume (Hz)")
      ->capture_default_str();
  sub->add_option("--date", flags->date,
                  "NMEA text with no date and no timestamps: the UTC date YYYY-MM-DD");
  sub->add_option("--msg-path", flags->msg_paths,
                  "folder of .msg files (a package, a workspace src/, an install tree) for bag "
                  "message types the bag does not describe; repeatable. Also searched: the "
                  "bag's folder, its parent and a workspace src/ above the bag")
      ->allow_extra_args(false)
      ->check(CLI::ExistingDirectory);
}

ReadOptions MakeReadOptions(const InputFlags& flags) {
  ReadOptions options;
  options.text_imu_rate_hz = flags.text_imu_rate_hz;
  options.date = flags.date;
  options.msg_paths = flags.msg_paths;
  if (!flags.columns.empty()) {
    std::string err = ParseColumnMap(flags.columns, &options.columns);
    if (!err.empty()) throw CommandError{"--columns: " + err, 2};
  }
  return options;
}

RecordingGroups GroupInputs(const InputFlags& flags) {
  RecordingGroups groups;
  Status st = GroupRecordings(flags.paths, MakeReadOptions(flags), GroupingOptions(), &groups);
  if (!st.ok()) throw CommandError{st.message(), 1};
  return groups;
}

Drive ReadInputs(const InputFlags& flags, StepTimes* steps) {
  const auto start = StepTimes::Clock::now();
  RecordingGroups groups = GroupInputs(flags);
  Status st = RequireOneRecording(groups, flags.paths, CommandArgs());
  if (!st.ok()) throw CommandError{st.message(), 1};
  Drive drive;
  st = ReadGroupedRecording(&groups, 0, MakeReadOptions(flags), &drive);
  if (!st.ok()) throw CommandError{st.message(), 1};
  if (steps) steps->Add("read", start);
  return drive;
}

namespace {
bool progress_line_open = false;  // a \r progress line is on the terminal

std::string& CommandLineStorage() {
  static std::string line;
  return line;
}
std::vector<std::string>& CommandArgsStorage() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

void SetCommandLine(int argc, char** argv) {
  std::string line;
  CommandArgsStorage().clear();
  for (int i = 0; i < argc; ++i) {
    std::string a = i == 0 ? std::string("navfuse") : std::string(argv[i]);
    CommandArgsStorage().push_back(a);
    const bool quote = a.find_first_of(" \t\"'") != std::string::npos;
    line += (i ? " " : "") + (quote ? "'" + a + "'" : a);
  }
  CommandLineStorage() = line;
}

const std::string& CommandLine() { return CommandLineStorage(); }
const std::vector<std::string>& CommandArgs() { return CommandArgsStorage(); }

void AddOutputOption(CLI::App* sub, JobFlags* flags) {
  sub->add_option("-o,--output", flags->out_dir, "output folder (created if missing)")->required();
}

void AddFullRateCsvOption(CLI::App* sub, JobFlags* flags) {
  sub->add_flag("--full-rate-csv", flags->full_rate_csv,
                "write baseline/ (the baseline's trajectory, headings, velocity and lateral "
                "CSVs) at every IMU sample; default: the sample nearest to every 0.2 s (5 Hz)");
}

void AddCalibrationOption(CLI::App* sub, JobFlags* flags, const std::string& what) {
  sub->add_option("--calibration", flags->calibration_path,
                  "calibration.json/.yaml, a summary.json or vn100_mag_compensation.txt from "
                  "navfuse calibrate: " +
                      what);
}

JobRequest MakeJobRequest(const std::string& command, const InputFlags& input,
                          const JobFlags& flags) {
  JobRequest r;
  r.command = command;
  r.inputs = input.paths;
  r.command_line = CommandLine();
  r.out_dir = flags.out_dir;
  if (flags.full_rate_csv || command == "filter") r.baseline_csv_interval_s = 0;
  if (!flags.calibration_path.empty()) {
    CalibrationFile file;
    Status st = ReadCalibrationFile(flags.calibration_path, &file);
    if (!st.ok()) throw CommandError{st.message(), 1};
    r.calibration = file;
  }
  return r;
}

void RunJobOrThrow(JobFunction job, const Drive& drive, const JobRequest& request) {
  JobOutput out;
  Status st = job(drive, request, &out);
  if (progress_line_open) std::fputc('\n', stderr);
  progress_line_open = false;
  if (!st.ok()) {
    // Errors about an output file already name it; data errors get the recording's name.
    const bool names_output = st.message().rfind(request.out_dir, 0) == 0;
    std::string what;
    for (const std::string& in : request.inputs) what += (what.empty() ? "" : ", ") + in;
    if (names_output || what.empty())
      what.clear();
    else
      what += ": ";
    throw CommandError{what + st.message(), 1};
  }
  std::fputs(out.text.c_str(), stdout);
  std::fflush(stdout);
}

std::string UnknownCommandMessage(CLI::App& app, int argc, char** argv) {
  if (argc >= 2 && argv[1][0] == '-') return "";
  const std::string given = argc >= 2 ? argv[1] : "";
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (argc >= 2 && sub->check_name(given)) return "";
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  const std::string what = argc >= 2 ? "unknown command '" + given + "'" : "no command given";
  return what + "; commands: " + names + " (navfuse COMMAND --help)";
}

void PrintSmootherProgress(const SmootherProgress& p) {
  static const bool tty = isatty(fileno(stderr));
  std::fprintf(stderr, "%ssmooth: %-28s iteration %3d  cost %.6g  %.1f s%s", tty ? "\r" : "",
               p.stage.c_str(), p.iteration, p.cost, p.elapsed_s, tty ? "   " : "\n");
  std::fflush(stderr);
  progress_line_open = tty;
}

}  // namespace navfuse::apps
