#include "estimator/outputs/export_choice.h"

#include <gtest/gtest.h>

namespace navfuse {
namespace {

TEST(ExportChoice, WithCirclesTopLevelIsTheSmoothersAndCirclesTheEllipseFit) {
  const ExportChoice c{true, ""};
  const nlohmann::json j = ExportsJson(c);
  EXPECT_EQ(j["top_level"]["source"], "smoother");
  EXPECT_FALSE(j["top_level"].contains("prior"));
  EXPECT_EQ(j["circles"]["source"], "circles");
  EXPECT_EQ(j["circles"]["dir"], "circles/");
  EXPECT_EQ(ExportsLine(c),
            "exports: the smoother's calibration (whole drive); circles/: the circles' ellipse "
            "fit\n");
  const std::string note = ExportsNote(c);
  EXPECT_NE(note.find("smoother's calibration"), std::string::npos);
  EXPECT_NE(note.find("circles/ holds the ellipse fit"), std::string::npos);
  EXPECT_EQ(note.find('\n'), std::string::npos);
}

TEST(ExportChoice, WithoutCirclesSaysWhyCirclesIsNotWritten) {
  const ExportChoice none{false, ""};
  EXPECT_TRUE(ExportsJson(none)["circles"]["source"].is_null());
  EXPECT_EQ(ExportsJson(none)["circles"]["why"], "no circles found in the recording");
  EXPECT_NE(ExportsLine(none).find("circles/: not written (no circles found"), std::string::npos);

  const ExportChoice file{false, "cal/calibration.yaml"};
  const nlohmann::json j = ExportsJson(file);
  EXPECT_EQ(j["top_level"]["prior"], "cal/calibration.yaml");
  EXPECT_NE(j["circles"]["why"].get<std::string>().find("--calibration cal/calibration.yaml"),
            std::string::npos);
  EXPECT_NE(ExportsNote(file).find("starting from cal/calibration.yaml"), std::string::npos);
}

}  // namespace
}  // namespace navfuse
