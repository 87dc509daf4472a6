#include <cstdio>

#include "apps/commands.h"
#include "drivers/info.h"

namespace navfuse::apps {
namespace {

// A folder or several inputs: what recordings they hold, and what was dropped or set apart.
std::string RecordingsListText(const RecordingGroups& groups, const InputFlags& input) {
  const std::string what = input.paths.size() == 1
                               ? input.paths.front()
                               : "the " + std::to_string(input.paths.size()) + " inputs";
  const size_t n = groups.recordings.size();
  std::string out =
      what + " holds " + std::to_string(n) + (n == 1 ? " recording:" : " recordings:");
  out += "\n";
  for (const auto& l : RecordingLines(groups)) out += "  " + l + "\n";
  for (const auto& note : groups.notes) out += "  note: " + note + "\n";
  return out;
}

}  // namespace

void AddInfoCommand(CLI::App& app) {
  struct Flags {
    InputFlags input;
    bool json = false;
    double gap_s = 0.5;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* sub = app.add_subcommand(
      "info",
      "counts, rates, duration, time span, gaps, rejected lines and units of recordings; for a "
      "folder, first the recordings it holds");
  AddInputOptions(sub, &flags->input);
  sub->add_flag("--json", flags->json, "print the report as JSON");
  sub->add_option("--gap", flags->gap_s, "report receive-time gaps longer than this (s)")
      ->capture_default_str();
  sub->callback([flags]() {
    RecordingGroups groups = GroupInputs(flags->input);
    const bool list = groups.from_folder || flags->input.paths.size() > 1;
    const bool several = groups.recordings.size() > 1;
    InfoOptions o;
    o.gap_threshold_s = flags->gap_s;
    nlohmann::json j;
    nlohmann::json recordings = RecordingsJson(groups);
    std::string text = list ? RecordingsListText(groups, flags->input) : "";
    for (size_t i = 0; i < groups.recordings.size(); ++i) {
      Drive drive;
      Status st = ReadGroupedRecording(&groups, i, MakeReadOptions(flags->input), &drive, !list);
      if (!st.ok()) throw CommandError{st.message(), 1};
      if (several) {
        recordings[i]["info"] = DriveInfoJson(drive, o);
        text += "\nrecording " + std::to_string(i + 1) + ":\n";
      }
      if (i == 0) j = DriveInfoJson(drive, o);  // the keys of one recording, as for a file
      text += DriveInfoText(drive, o);
    }
    j["recordings"] = recordings;
    j["input_notes"] = groups.notes;
    if (flags->json) {
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%s", text.c_str());
    }
  });
}

}  // namespace navfuse::apps
