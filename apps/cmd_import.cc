#include <cstdio>

#include "apps/commands.h"
#include "drivers/drive_log.h"
#include "drivers/repeated_lines.h"

namespace navfuse::apps {

void AddImportCommand(CLI::App& app) {
  struct Flags {
    InputFlags input;
    std::string output;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* sub = app.add_subcommand("import", "convert recordings to a navfuse drive log");
  AddInputOptions(sub, &flags->input);
  sub->add_option("-o,--output", flags->output, "the drive log to write")->required();
  sub->callback([flags]() {
    Drive drive = ReadInputs(flags->input);
    const size_t repeated = DropRepeatedGpsLines(&drive);
    std::string dropped;
    if (repeated > 0) {
      dropped = std::to_string(repeated) +
                " repeated GPS lines (the fix time and position of the line before) left out";
      drive.comments.insert(drive.comments.begin(), {0, "note: " + dropped});
      dropped = "; " + dropped;
    }
    Status st = WriteDriveLog(drive, flags->output);
    if (!st.ok()) throw CommandError{st.message()};
    std::fprintf(stderr, "wrote %s: %zu lines (%zu IMU samples, %zu GPS fixes, %zu rejected%s)\n",
                 flags->output.c_str(), drive.lines.size(), drive.imu.size(), drive.gps.size(),
                 drive.rejects.size(), dropped.c_str());
  });
}

}  // namespace navfuse::apps
