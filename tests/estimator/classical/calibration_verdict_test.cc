#include "estimator/classical/calibration_verdict.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimator/common/attitude.h"

namespace navfuse {
namespace {

// A fit that passes every check: 5 turns, 3% residual, 10% spread, the dipole model's field in
// Boston, b_z from the dipole model there.
MagCalibrationResult GoodFit() {
  MagCalibrationResult r;
  r.gps_lat_deg = 42.34;
  r.gps_lon_deg = -71.09;
  r.ellipse.heading_sweep_turns = 5;
  r.ellipse.residual_rel = 0.03;
  r.ellipse.radius_spread_rel = 0.10;
  r.ellipse.field_gauss = DipoleFieldAt(r.gps_lat_deg, r.gps_lon_deg).horizontal_gauss;
  r.inclination_deg = 68.4;
  r.inclination_source = "dipole model at lat 42.3400 lon -71.0900";
  r.sigma.hard_iron_gauss.z() = 0.207;
  return r;
}

const VerdictCheck& Check(const CalibrationVerdict& v, const std::string& name) {
  for (const VerdictCheck& c : v.checks)
    if (c.name == name) return c;
  ADD_FAILURE() << "no check " << name;
  return v.checks.front();
}

Grade GradeOf(const MagCalibrationResult& r, const std::string& name) {
  return Check(GradeCalibration(r, VerdictOptions{}), name).grade;
}

TEST(CalibrationVerdictTest, GoodFitIsGoodWithFiveChecks) {
  const CalibrationVerdict v = GradeCalibration(GoodFit(), VerdictOptions{});
  EXPECT_EQ(v.grade, Grade::kGood);
  ASSERT_EQ(v.checks.size(), 5u);
  for (const VerdictCheck& c : v.checks) EXPECT_EQ(c.grade, Grade::kGood) << c.text;
  EXPECT_EQ(v.summary.rfind("good: ", 0), 0u) << v.summary;
}

TEST(CalibrationVerdictTest, TurnsBoundaries) {
  const VerdictOptions o;
  MagCalibrationResult r = GoodFit();
  r.ellipse.heading_sweep_turns = o.good_turns;
  EXPECT_EQ(GradeOf(r, "turns"), Grade::kGood);
  r.ellipse.heading_sweep_turns = o.good_turns - 1e-6;
  EXPECT_EQ(GradeOf(r, "turns"), Grade::kMarginal);
  r.ellipse.heading_sweep_turns = o.marginal_turns;
  EXPECT_EQ(GradeOf(r, "turns"), Grade::kMarginal);
  r.ellipse.heading_sweep_turns = o.marginal_turns - 1e-6;
  EXPECT_EQ(GradeOf(r, "turns"), Grade::kPoor);
  EXPECT_EQ(Check(GradeCalibration(r, o), "turns").unit, "turns");
}

TEST(CalibrationVerdictTest, ResidualBoundaries) {
  const VerdictOptions o;
  MagCalibrationResult r = GoodFit();
  r.ellipse.residual_rel = o.good_residual_rel;
  EXPECT_EQ(GradeOf(r, "fit_residual"), Grade::kGood);
  r.ellipse.residual_rel = o.good_residual_rel + 1e-6;
  EXPECT_EQ(GradeOf(r, "fit_residual"), Grade::kMarginal);
  r.ellipse.residual_rel = o.marginal_residual_rel;
  EXPECT_EQ(GradeOf(r, "fit_residual"), Grade::kMarginal);
  r.ellipse.residual_rel = o.marginal_residual_rel + 1e-6;
  EXPECT_EQ(GradeOf(r, "fit_residual"), Grade::kPoor);
  r.ellipse.residual_rel = std::nan("");
  EXPECT_EQ(GradeOf(r, "fit_residual"), Grade::kPoor);
}

TEST(CalibrationVerdictTest, SpreadBoundaries) {
  const VerdictOptions o;
  MagCalibrationResult r = GoodFit();
  r.ellipse.radius_spread_rel = o.good_radius_spread_rel;
  EXPECT_EQ(GradeOf(r, "radius_spread"), Grade::kGood);
  r.ellipse.radius_spread_rel = o.good_radius_spread_rel + 1e-6;
  EXPECT_EQ(GradeOf(r, "radius_spread"), Grade::kMarginal);
  r.ellipse.radius_spread_rel = o.marginal_radius_spread_rel + 1e-6;
  EXPECT_EQ(GradeOf(r, "radius_spread"), Grade::kPoor);
}

TEST(CalibrationVerdictTest, FieldAgainstTheDipoleModelEitherWay) {
  const VerdictOptions o;
  MagCalibrationResult r = GoodFit();
  const double expected = r.ellipse.field_gauss;
  for (double sign : {1.0, -1.0}) {
    r.ellipse.field_gauss = expected * std::pow(o.good_field_factor * 0.999, sign);
    EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kGood) << sign;
    r.ellipse.field_gauss = expected * std::pow(o.good_field_factor * 1.001, sign);
    EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kMarginal) << sign;
    r.ellipse.field_gauss = expected * std::pow(o.marginal_field_factor * 1.001, sign);
    EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kPoor) << sign;
  }
}

TEST(CalibrationVerdictTest, FieldWithoutGpsOnlyAgainstTheEarthsRange) {
  const VerdictOptions o;
  MagCalibrationResult r = GoodFit();
  r.gps_lat_deg = r.gps_lon_deg = std::nan("");
  r.ellipse.field_gauss = 0.5 * (o.min_field_no_gps_gauss + o.max_field_no_gps_gauss);
  EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kGood);
  r.ellipse.field_gauss = 0.99 * o.min_field_no_gps_gauss;
  EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kMarginal);
  r.ellipse.field_gauss = 1.01 * o.max_field_no_gps_gauss;
  EXPECT_EQ(GradeOf(r, "field_strength"), Grade::kMarginal);
}

TEST(CalibrationVerdictTest, BzFromTheDefaultDipIsMarginalAndAlwaysNamedAssumed) {
  MagCalibrationResult r = GoodFit();
  CalibrationVerdict v = GradeCalibration(r, VerdictOptions{});
  EXPECT_EQ(Check(v, "b_z_source").grade, Grade::kGood);
  EXPECT_EQ(v.b_z_note,
            "from an assumed dip of 68.4 deg (dipole model at 42.34 N -71.09 E), not measured: "
            "sigma 207 mG");
  r.inclination_source = "option";
  EXPECT_EQ(GradeOf(r, "b_z_source"), Grade::kGood);
  r.inclination_source = "default (no GPS)";
  v = GradeCalibration(r, VerdictOptions{});
  EXPECT_EQ(Check(v, "b_z_source").grade, Grade::kMarginal);
  EXPECT_EQ(v.grade, Grade::kMarginal);
  EXPECT_NE(v.b_z_note.find("not measured"), std::string::npos) << v.b_z_note;
}

TEST(CalibrationVerdictTest, WorstCheckDecidesAndTheSummarySaysWhy) {
  MagCalibrationResult r = GoodFit();
  r.ellipse.heading_sweep_turns = 2.5;  // marginal
  r.ellipse.residual_rel = 0.172;       // poor
  const CalibrationVerdict v = GradeCalibration(r, VerdictOptions{});
  EXPECT_EQ(v.grade, Grade::kPoor);
  EXPECT_EQ(v.summary,
            "poor: the fit residual is 17.2% of the field (good up to 5%, poor above 10%)");
  const nlohmann::json j = VerdictToJson(v);
  EXPECT_EQ(j["grade"], "poor");
  EXPECT_EQ(j["summary"], v.summary);
  ASSERT_EQ(j["checks"].size(), 5u);
  EXPECT_EQ(j["checks"][0]["name"], "turns");
  EXPECT_DOUBLE_EQ(j["checks"][0]["value"].get<double>(), 2.5);
  EXPECT_EQ(j["checks"][0]["unit"], "turns");
  EXPECT_EQ(j["checks"][0]["grade"], "marginal");
  EXPECT_EQ(j["checks"][0]["text"], "2.5 turns covered (good from 3, poor below 1.5)");
}

TEST(CalibrationVerdictTest, OptionsMoveTheBoundaries) {
  MagCalibrationResult r = GoodFit();
  r.ellipse.heading_sweep_turns = 2.5;
  VerdictOptions o;
  o.good_turns = 2;
  EXPECT_EQ(Check(GradeCalibration(r, o), "turns").grade, Grade::kGood);
}

TEST(CalibrationVerdictTest, GradeNamesRoundTrip) {
  for (Grade g : {Grade::kGood, Grade::kMarginal, Grade::kPoor}) {
    Grade back = Grade::kGood;
    ASSERT_TRUE(ParseGrade(GradeName(g), &back));
    EXPECT_EQ(back, g);
  }
  Grade g;
  EXPECT_FALSE(ParseGrade("fine", &g));
}

TEST(DipoleFieldTest, BostonNearTheRealField) {
  // WMM 2020 at Boston: horizontal 0.196 G, total 0.515 G, dip 66.5 deg.
  const DipoleField f = DipoleFieldAt(42.34, -71.09);
  EXPECT_NEAR(f.horizontal_gauss, 0.196, 0.2 * 0.196);
  EXPECT_NEAR(f.total_gauss, 0.515, 0.1 * 0.515);
  EXPECT_NEAR(f.inclination_deg, 66.5, 3.0);
  EXPECT_NEAR(f.horizontal_gauss, f.total_gauss * std::cos(f.inclination_deg * M_PI / 180), 1e-9);
}

}  // namespace
}  // namespace navfuse
