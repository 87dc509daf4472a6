#include "estimator/classical/calibration_verdict.h"

#include <algorithm>
#include <cmath>

#include "drivers/format.h"
#include "estimator/common/attitude.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace {

// Larger is better: good from good_from, marginal from marginal_from.
Grade AtLeast(double v, double good_from, double marginal_from) {
  if (v >= good_from) return Grade::kGood;
  return v >= marginal_from ? Grade::kMarginal : Grade::kPoor;
}
// Smaller is better: good up to good_to, marginal up to marginal_to (NaN is poor).
Grade AtMost(double v, double good_to, double marginal_to) {
  if (v <= good_to) return Grade::kGood;
  return v <= marginal_to ? Grade::kMarginal : Grade::kPoor;
}

VerdictCheck TurnsCheck(const EllipseFit& e, const VerdictOptions& o) {
  VerdictCheck c{"turns", e.heading_sweep_turns, "turns",
                 AtLeast(e.heading_sweep_turns, o.good_turns, o.marginal_turns), ""};
  c.text = Printf("%.1f turns covered (good from %g, poor below %g)", c.value, o.good_turns,
                  o.marginal_turns);
  return c;
}

VerdictCheck ResidualCheck(const EllipseFit& e, const VerdictOptions& o) {
  VerdictCheck c{"fit_residual", 100 * e.residual_rel, "%",
                 AtMost(e.residual_rel, o.good_residual_rel, o.marginal_residual_rel), ""};
  c.text = Printf("the fit residual is %.1f%% of the field (good up to %g%%, poor above %g%%)",
                  c.value, 100 * o.good_residual_rel, 100 * o.marginal_residual_rel);
  return c;
}

VerdictCheck SpreadCheck(const EllipseFit& e, const VerdictOptions& o) {
  VerdictCheck c{
      "radius_spread", 100 * e.radius_spread_rel, "%",
      AtMost(e.radius_spread_rel, o.good_radius_spread_rel, o.marginal_radius_spread_rel), ""};
  c.text = Printf(
      "the corrected radius spreads %.0f%% of the field from its 5th to 95th percentile "
      "(good up to %g%%, poor above %g%%)",
      c.value, 100 * o.good_radius_spread_rel, 100 * o.marginal_radius_spread_rel);
  return c;
}

bool HavePosition(const MagCalibrationResult& r) {
  return std::isfinite(r.gps_lat_deg) && std::isfinite(r.gps_lon_deg);
}

std::string Place(const MagCalibrationResult& r) {
  return Printf("%.2f N %.2f E", r.gps_lat_deg, r.gps_lon_deg);
}

VerdictCheck FieldCheck(const MagCalibrationResult& r, const VerdictOptions& o) {
  const double b = r.ellipse.field_gauss;
  VerdictCheck c{"field_strength", b, "G", Grade::kGood, ""};
  if (!HavePosition(r)) {
    const bool inside = b >= o.min_field_no_gps_gauss && b <= o.max_field_no_gps_gauss;
    c.grade = inside ? Grade::kGood : Grade::kMarginal;
    c.text = Printf(
        "the horizontal field is %.3f G; without GPS it is held only against the %g-%g G the "
        "Earth's horizontal field has off the magnetic poles (marginal outside)",
        b, o.min_field_no_gps_gauss, o.max_field_no_gps_gauss);
    return c;
  }
  const double expected = DipoleFieldAt(r.gps_lat_deg, r.gps_lon_deg).horizontal_gauss;
  const double ratio = b / expected;
  const double factor = ratio >= 1 ? ratio : 1 / ratio;
  c.grade = AtMost(factor, o.good_field_factor, o.marginal_field_factor);
  c.text = Printf(
      "the horizontal field is %.3f G, %.2f times the %.3f G of the dipole model at %s (the "
      "model is good to about 15%%; good within a factor %g, poor beyond %g)",
      b, ratio, expected, Place(r).c_str(), o.good_field_factor, o.marginal_field_factor);
  return c;
}

std::string DipSource(const MagCalibrationResult& r) {
  if (r.inclination_source == "option") return "given by --inclination";
  if (r.inclination_source.rfind("dipole model", 0) == 0) return "dipole model at " + Place(r);
  return "a default: no GPS to place the dipole model";
}

VerdictCheck BzCheck(const MagCalibrationResult& r, const VerdictOptions& o,
                     std::string* b_z_note) {
  const double sigma = r.sigma.hard_iron_gauss.z();
  const bool placed =
      r.inclination_source == "option" || r.inclination_source.rfind("dipole model", 0) == 0;
  VerdictCheck c{"b_z_source", sigma, "G", placed ? Grade::kGood : Grade::kMarginal, ""};
  *b_z_note = Printf("from an assumed dip of %.1f deg (%s), not measured: sigma %.0f mG",
                     r.inclination_deg, DipSource(r).c_str(), 1000 * sigma);
  const double heading_deg =
      std::atan2(sigma * std::sin(o.slope_deg * kDeg), r.ellipse.field_gauss) / kDeg;
  c.text = "b_z is " + *b_z_note +
           Printf(" (up to %.1f deg of heading on a %g deg slope; level roads do not use it)",
                  heading_deg, o.slope_deg);
  return c;
}

std::string Summary(const CalibrationVerdict& v) {
  std::string s = GradeName(v.grade);
  if (v.grade == Grade::kGood)
    return s + Printf(
                   ": all %zu checks pass (turns, fit residual, radius spread, field "
                   "strength, b_z source)",
                   v.checks.size());
  std::string worst;
  for (const VerdictCheck& c : v.checks)
    if (c.grade == v.grade) worst += (worst.empty() ? "" : "; ") + c.text;
  return s + ": " + worst;
}

}  // namespace

const char* GradeName(Grade g) {
  switch (g) {
    case Grade::kGood:
      return "good";
    case Grade::kMarginal:
      return "marginal";
    case Grade::kPoor:
      return "poor";
  }
  return "poor";
}

bool ParseGrade(const std::string& name, Grade* g) {
  for (Grade c : {Grade::kGood, Grade::kMarginal, Grade::kPoor})
    if (name == GradeName(c)) return *g = c, true;
  return false;
}

CalibrationVerdict GradeCalibration(const MagCalibrationResult& r, const VerdictOptions& o) {
  CalibrationVerdict v;
  v.checks = {TurnsCheck(r.ellipse, o), ResidualCheck(r.ellipse, o), SpreadCheck(r.ellipse, o),
              FieldCheck(r, o), BzCheck(r, o, &v.b_z_note)};
  for (const VerdictCheck& c : v.checks) v.grade = std::max(v.grade, c.grade);
  v.summary = Summary(v);
  return v;
}

nlohmann::json VerdictToJson(const CalibrationVerdict& v) {
  nlohmann::json checks = nlohmann::json::array();
  for (const VerdictCheck& c : v.checks) {
    checks.push_back({{"name", c.name},
                      {"value", std::isfinite(c.value) ? nlohmann::json(c.value) : nullptr},
                      {"unit", c.unit},
                      {"grade", GradeName(c.grade)},
                      {"text", c.text}});
  }
  return {{"grade", GradeName(v.grade)}, {"summary", v.summary}, {"checks", checks}};
}

}  // namespace navfuse
