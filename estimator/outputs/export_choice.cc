#include "estimator/outputs/export_choice.h"

namespace navfuse {
namespace {

constexpr const char* kFiles =
    "calibration.json, calibration.yaml, vn100_mag_compensation.txt, ardupilot.param, "
    "px4.params, magcal.m";

// Why circles/ is not written, or empty when it is.
std::string NoCirclesReason(const ExportChoice& c) {
  if (c.have_circles) return "";
  if (!c.calibration_file.empty())
    return "circles not searched: --calibration " + c.calibration_file + " was given";
  return "no circles found in the recording";
}

}  // namespace

nlohmann::json ExportsJson(const ExportChoice& c) {
  nlohmann::json top = {
      {"source", "smoother"},
      {"files", kFiles},
      {"why",
       "the smoother's estimate from the whole drive, hard and soft iron solved together with "
       "the heading against the GPS track: the magnetometer as mounted and driven, with 1 sigma"}};
  if (!c.calibration_file.empty()) top["prior"] = c.calibration_file;
  nlohmann::json circles;
  if (c.have_circles)
    circles = {{"source", "circles"},
               {"dir", "circles/"},
               {"why",
                "the ellipse fit on the circles found in the recording alone, without GPS: "
                "a few minutes of turning, the check on the smoother's"}};
  else
    circles = {{"source", nullptr}, {"dir", nullptr}, {"why", NoCirclesReason(c)}};
  return {{"top_level", top}, {"circles", circles}};
}

std::string ExportsNote(const ExportChoice& c) {
  std::string s =
      "The calibration files at the top of the output folder (" + std::string(kFiles) +
      ") hold the smoother's calibration, estimated from the whole drive together with the "
      "heading against the GPS track" +
      (c.calibration_file.empty() ? "" : " (starting from " + c.calibration_file + ")") +
      ": load these into the sensor or the autopilot, since they describe the magnetometer as "
      "mounted and driven and carry their 1 sigma. ";
  if (c.have_circles)
    s += "circles/ holds the ellipse fit on the circles alone, without GPS: load it only where "
         "the drive's own estimate is poorly determined (a large sigma in calibration.json), and "
         "otherwise use it to check the smoother's; a large difference between the two points to "
         "a poor circle fit or to iron that the circles did not see.";
  else
    s += "No circles' calibration is written (" + NoCirclesReason(c) + ").";
  return s;
}

std::string ExportsLine(const ExportChoice& c) {
  return "exports: the smoother's calibration (whole drive); circles/: " +
         (c.have_circles ? std::string("the circles' ellipse fit")
                         : "not written (" + NoCirclesReason(c) + ")") +
         "\n";
}

}  // namespace navfuse
