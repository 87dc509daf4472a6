// A verdict on a circles calibration: good / marginal / poor, the worst of five checks, so a
// user knows at a glance whether to load it. The idea follows the autopilots' own compass
// calibrations: ArduPilot's CompassCalibrator accepts a fit only when its fitness (RMS of the
// samples' distance from the fitted sphere, in mG) is below COMPASS_CAL_FIT, its radius lies
// within a plausible range and, with a GPS fix, within a scale factor of the World Magnetic
// Model's intensity there, and the samples cover every direction; PX4 asks for every
// orientation, checks the sphere fit and compares the field with the WMM's. A car circles in a
// plane, so here coverage is turns of heading, the fit is the levelled 2-D ellipse, and the
// expected field is the dipole model's horizontal one (attitude.h).
//
// b_z is never measured by the circles fit (level circles do not observe it; mag_calibration.h):
// it always comes from an assumed dip. That assumption does not make a calibration marginal by
// itself: heading on a level road does not use b_z, so a grade every car's circles would get
// would say nothing. The check is good with the dip of the dipole model at the GPS position or
// one the user gave, and marginal with the default dip (no GPS: the place is unknown); its text
// and every export say that b_z is assumed, with its sigma and what that sigma does to heading
// on a slope.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimator/classical/mag_calibration.h"

namespace navfuse {

enum class Grade { kGood = 0, kMarginal = 1, kPoor = 2 };  // ordered: worse is larger
// "good", "marginal", "poor".
const char* GradeName(Grade g);
// The grade named by "good"/"marginal"/"poor"; false for anything else.
bool ParseGrade(const std::string& name, Grade* g);

// Thresholds, calibrated on the circles runs in ../shared/datasets (README, calibrate): the
// four good runs lie at 4-5 turns, residual 2.4-3.9%, spread 8-13%, field 0.95-1.25 of the
// dipole model's; makiseyuki (2.5 turns, 8.3%, 27%, 0.52) is marginal, muhammadrafikh (17%,
// 59%) poor.
struct VerdictOptions {
  // Heading sweep of the corrected field, turns. 3 and more average the disturbances that
  // depend on heading (the lab asks for 4-5); below 1.5 most headings are seen once.
  double good_turns = 3.0;
  double marginal_turns = 1.5;
  // RMS ellipse residual / field. ArduPilot's default COMPASS_CAL_FIT of 16 mG is 3-5% of
  // a 300-500 mG sphere; above 10% the field is disturbed or the sensor not rigidly mounted.
  double good_residual_rel = 0.05;
  double marginal_residual_rel = 0.10;
  // p5-p95 spread of the corrected radius / field. A Gaussian residual spreads 3.3 times its
  // RMS, so 15% and 30% match the residual's thresholds; a spread past them with a small RMS
  // is a disturbance over part of the circles.
  double good_radius_spread_rel = 0.15;
  double marginal_radius_spread_rel = 0.30;
  // Horizontal field against the dipole model's at the GPS position, as a factor either way.
  // The model is good to about 15%, sensor scale and the car's body add some: within 1.5
  // good; beyond 2 the field is not the Earth's as expected there (units, shielding, a
  // nearby magnet).
  double good_field_factor = 1.5;
  double marginal_field_factor = 2.0;
  // Without GPS: the horizontal field where people drive (off the magnetic poles), G.
  double min_field_no_gps_gauss = 0.1;
  double max_field_no_gps_gauss = 0.4;
  // Road slope for stating what b_z's sigma does to heading (not a threshold), deg.
  double slope_deg = 2.0;
};

struct VerdictCheck {
  std::string name;  // "turns", "fit_residual", "radius_spread", "field_strength", "b_z_source"
  double value = 0;
  std::string unit;
  Grade grade = Grade::kGood;
  std::string text;  // in words, with the threshold it was held against
};

struct CalibrationVerdict {
  Grade grade = Grade::kGood;  // the worst check's
  std::string summary;         // "poor: the fit residual is 17.2% of the field (poor above 10%)"
  std::vector<VerdictCheck> checks;
  // "from an assumed dip of 68.4 deg (dipole model at 42.34 N -71.09 E), not measured: sigma
  // 207 mG", for the exports to put next to the z value.
  std::string b_z_note;
};

// Grades the circles fit; the GPS position is r.gps_lat_deg/lon_deg (NaN: unknown).
CalibrationVerdict GradeCalibration(const MagCalibrationResult& r, const VerdictOptions& o);

// {"grade", "summary", "checks": [{"name", "value", "unit", "grade", "text"}]}
nlohmann::json VerdictToJson(const CalibrationVerdict& v);

}  // namespace navfuse
