#include "estimator/outputs/option_fields.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimator/outputs/summary.h"

namespace navfuse {
namespace {

TEST(OptionFields, FromJsonSetsWhatToJsonPrints) {
  SmootherOptions o;
  nlohmann::json j = SmootherOptionsToJson(o);
  j["knot_interval_s"] = 0.37;
  j["max_iterations"] = 7;
  j["use_gps_velocity"] = !o.model.use_gps_velocity;
  SmootherOptions back;
  EXPECT_EQ(OptionsFromJson(j, &back, SmootherOptionFields()), "");
  EXPECT_EQ(back.knots.knot_interval_s, 0.37);
  EXPECT_EQ(back.solver.max_iterations, 7);
  EXPECT_EQ(back.model.use_gps_velocity, !o.model.use_gps_velocity);
  EXPECT_EQ(SmootherOptionsToJson(back), j);
}

TEST(OptionFields, NullIsNaNAndPrintsAsNull) {
  CalibrationOptions o;
  o.inclination_deg = 60;
  EXPECT_EQ(OptionsFromJson({{"inclination_deg", nullptr}}, &o, CalibrationOptionFields()), "");
  EXPECT_TRUE(std::isnan(o.inclination_deg));
  EXPECT_TRUE(CalibrationOptionsToJson(o, VerdictOptions())["inclination_deg"].is_null());
}

TEST(OptionFields, VerdictThresholdsAreTheCalibrationOptionsVerdict) {
  VerdictOptions v;
  EXPECT_EQ(OptionsFromJson({{"good_turns", 2.0}}, &v, VerdictOptionFields()), "");
  EXPECT_EQ(v.good_turns, 2.0);
  const nlohmann::json j = CalibrationOptionsToJson(CalibrationOptions(), v);
  EXPECT_EQ(j["verdict"]["good_turns"], 2.0);
  EXPECT_EQ(j["verdict"]["marginal_turns"], VerdictOptions().marginal_turns);
  EXPECT_EQ(j["verdict"].size(), 11u);
}

TEST(OptionFields, UnknownNameAndWrongTypeAreNamed) {
  FilterOptions o;
  EXPECT_EQ(OptionsFromJson({{"crossover_hz", 0.1}, {"crossover", 0.2}}, &o, FilterOptionFields()),
            "unknown option 'crossover'");
  EXPECT_EQ(OptionsFromJson({{"crossover_hz", "fast"}}, &o, FilterOptionFields()),
            "crossover_hz: expected a number");
  EXPECT_EQ(OptionsFromJson({{"clamp_negative_speed", 1}}, &o, FilterOptionFields()),
            "clamp_negative_speed: expected true or false");
  SmootherOptions s;
  EXPECT_EQ(OptionsFromJson({{"max_iterations", 2.5}}, &s, SmootherOptionFields()),
            "max_iterations: expected an integer");
  EXPECT_EQ(OptionsFromJson(nlohmann::json::array(), &o, FilterOptionFields()),
            "options: expected an object");
}

}  // namespace
}  // namespace navfuse
