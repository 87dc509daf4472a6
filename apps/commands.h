// One function per subcommand: each adds its CLI11 subcommand with its options and a callback
// that turns them into library calls. Errors reach the user as one line and a non-zero exit.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/recording.h"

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
};
// Adds RECORDING... and the shared reading options to sub.
void AddInputOptions(CLI::App* sub, InputFlags* flags);
// Reads the recordings; throws CommandError with the reader's one-line message on failure.
Drive ReadInputs(const InputFlags& flags);

// For subcommands whose issue has not landed yet: says so and exits non-zero.
void AddNotBuiltCommand(CLI::App& app, const std::string& name, const std::string& what);

}  // namespace navfuse::apps
