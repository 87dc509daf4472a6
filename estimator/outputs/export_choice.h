// Which calibration the exports of smooth and compare hold: the smoother's (the top-level files)
// and the circles' ellipse fit (circles/), for summary.json "exports" and "exports_note" and the
// terminal's "exports:" line.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace navfuse {

struct ExportChoice {
  bool have_circles = false;     // circles found in the recording: circles/ written
  std::string calibration_file;  // --calibration (the smoother's prior); empty when none given
};

// {"top_level": {source, files, why}, "circles": {source, dir, why} or {source: null, why}}.
nlohmann::json ExportsJson(const ExportChoice& choice);
// One paragraph of plain text: which files to load and why.
std::string ExportsNote(const ExportChoice& choice);
// "exports: the smoother's calibration (whole drive); circles/: ..." with a newline.
std::string ExportsLine(const ExportChoice& choice);

}  // namespace navfuse
