// --calibration files (ReadCalibrationFile): every format calibrate exports that holds the iron,
// and a one-line message naming the file and the formats for anything else.
#include <gtest/gtest.h>

#include <fstream>

#include "estimator/jobs/pipeline.h"
#include "estimator/outputs/exports.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using testing::Slurp;
using testing::TempDir;

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

Calibration Example() {
  Calibration c;
  c.hard_iron_gauss = Eigen::Vector3d(0.15916391, -0.08285737, 0.2159222);
  c.soft_iron << 1.04946216, 0.02231285, -0.0123, 0.02231285, 0.95334344, 0.004, 0.001, -0.002,
      0.99;
  c.heading_offset_deg = -14.5;
  return c;
}

// ReadCalibrationFile's error on a file holding text; "" when it reads.
std::string ErrorOn(const TempDir& dir, const std::string& name, const std::string& text) {
  Write(dir.File(name), text);
  CalibrationFile f;
  return ReadCalibrationFile(dir.File(name), &f).message();
}

bool OneCleanLine(const std::string& s) {
  for (char ch : s)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e)
      return false;
  return !s.empty();
}

TEST(ReadCalibrationFile, Vn100ScriptRoundTripsTheExport) {
  TempDir dir;
  const Calibration c = Example();
  Calibration sigma;
  sigma.hard_iron_gauss = Eigen::Vector3d(0.004, 0.003, 0.2);
  ASSERT_TRUE(
      WriteCalibrationExports(c, &sigma, CalibrationProvenance(), dir.path().string()).ok());
  CalibrationFile script, json;
  const std::string path = dir.File("vn100_mag_compensation.txt");
  const Status st = ReadCalibrationFile(path, &script);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_TRUE(ReadCalibrationFile(dir.File("calibration.json"), &json).ok());
  CalibrationFile yaml;  // opens with a comment line, as a script may
  ASSERT_TRUE(ReadCalibrationFile(dir.File("calibration.yaml"), &yaml).ok());
  EXPECT_EQ(yaml.calibration.heading_offset_deg, -14.5);
  EXPECT_EQ(script.path, path);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(script.calibration.hard_iron_gauss[i], c.hard_iron_gauss[i], 1e-8);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(script.calibration.soft_iron(i, k), json.calibration.soft_iron(i, k), 1e-8);
  }
  // Register 23 holds the iron only: sigma unknown (zero), the rest at the defaults.
  EXPECT_EQ(script.sigma.hard_iron_gauss, Eigen::Vector3d::Zero());
  EXPECT_EQ(script.sigma.soft_iron, Eigen::Matrix3d::Zero());
  EXPECT_EQ(script.calibration.heading_offset_deg, 0.0);
  // Comment lines (as an export's note) are skipped.
  Write(dir.File("commented.txt"), "# navfuse: circles of 5.0 turns\r\n" + Slurp(path));
  CalibrationFile commented;
  ASSERT_TRUE(ReadCalibrationFile(dir.File("commented.txt"), &commented).ok());
  EXPECT_EQ(commented.calibration.soft_iron, script.calibration.soft_iron);
}

TEST(ReadCalibrationFile, BadVn100ScriptNamesTheFileAndLine) {
  TempDir dir;
  const std::string err = ErrorOn(dir, "s.txt", "$VNWRG,23,1,0,0,0,1,0,0,0,1,0.1,0.2,0.3*00\r\n");
  EXPECT_EQ(err.rfind(dir.File("s.txt") + ": VN-100 script line 1: bad checksum", 0), 0u) << err;
}

TEST(ReadCalibrationFile, AnImageIsOneCleanLineNamingTheFormats) {
  TempDir dir;
  const std::string err =
      ErrorOn(dir, "pic.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe", 17));
  EXPECT_TRUE(OneCleanLine(err)) << err;
  EXPECT_EQ(err.rfind(dir.File("pic.png") + ": not a calibration file (binary data)", 0), 0u)
      << err;
  EXPECT_NE(err.find("calibration.json"), std::string::npos) << err;
  EXPECT_NE(err.find("vn100_mag_compensation.txt"), std::string::npos) << err;
}

TEST(ReadCalibrationFile, BrokenJsonSaysWhere) {
  TempDir dir;
  EXPECT_EQ(
      ErrorOn(dir, "c.json", "{\n  \"calibration\": {\n    \"hard_iron_gauss\": [1, 2,, 3]\n"),
      dir.File("c.json") + ": not valid JSON at line 3, column 30");
  const std::string text = ErrorOn(dir, "notes.txt", "my calibration: hard iron 0.1 0.2 0.3\n");
  EXPECT_EQ(text.rfind(dir.File("notes.txt") + ": not a calibration file; ", 0), 0u) << text;
}

}  // namespace
}  // namespace navfuse
