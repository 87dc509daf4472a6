#include <cstdio>

#include "apps/commands.h"
#include "drivers/info.h"

namespace navfuse::apps {

void AddInfoCommand(CLI::App& app) {
  struct Flags {
    InputFlags input;
    bool json = false;
    double gap_s = 0.5;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* sub = app.add_subcommand(
      "info", "counts, rates, duration, time span, gaps, rejected lines and units of recordings");
  AddInputOptions(sub, &flags->input);
  sub->add_flag("--json", flags->json, "print the report as JSON");
  sub->add_option("--gap", flags->gap_s, "report receive-time gaps longer than this (s)")
      ->capture_default_str();
  sub->callback([flags]() {
    Drive drive = ReadInputs(flags->input);
    InfoOptions o;
    o.gap_threshold_s = flags->gap_s;
    if (flags->json) {
      std::printf("%s\n", DriveInfoJson(drive, o).dump(2).c_str());
    } else {
      std::printf("%s", DriveInfoText(drive, o).c_str());
    }
  });
}

}  // namespace navfuse::apps
