#include "estimator/outputs/exports.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "drivers/sentences.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::navfuse::testing::RunCommand;
using ::navfuse::testing::SourcePath;
using ::navfuse::testing::TempDir;

// A calibration with a general (non-symmetric) soft iron: scale, shear and a few degrees of
// rotation, as the smoother can produce.
Calibration RandomCalibration(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Calibration c;
  c.hard_iron_gauss = Eigen::Vector3d(0.21 * u(rng), 0.15 * u(rng), 0.08 * u(rng));
  Eigen::Matrix3d sym;
  sym << 1.2 + 0.1 * u(rng), 0.08 * u(rng), 0.03 * u(rng), 0, 0.8 + 0.1 * u(rng), 0.04 * u(rng), 0,
      0, 1.0 + 0.1 * u(rng);
  sym(1, 0) = sym(0, 1), sym(2, 0) = sym(0, 2), sym(2, 1) = sym(1, 2);
  c.soft_iron = RotationFromRpyDeg(2.0 * u(rng), 3.0 * u(rng), 6.0 * u(rng)) * sym;
  return c;
}

std::vector<Eigen::Vector3d> RandomRaw(uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d v(g(rng), g(rng), g(rng));
    out.push_back(0.5 * v.normalized() + Eigen::Vector3d(0.1, -0.2, 0.05));
  }
  return out;
}

Eigen::Vector3d Navfuse(const Calibration& c, const Eigen::Vector3d& m) {
  return c.soft_iron * (m - c.hard_iron_gauss);
}

void ExpectClose(const Eigen::Vector3d& got, const Eigen::Vector3d& want, const char* what) {
  EXPECT_LE((got - want).norm(), 1e-6 * want.norm())
      << what << ": got " << got.transpose() << " want " << want.transpose();
}

using ::navfuse::testing::HaveTool;

using ::navfuse::testing::Slurp;

TEST(SoftIronPolarTest, RecoversRotationAndSymmetricPart) {
  Eigen::Matrix3d p;
  p << 1.3, 0.05, -0.02, 0.05, 0.7, 0.03, -0.02, 0.03, 1.1;
  const Eigen::Matrix3d r = RotationFromRpyDeg(1.5, -2.0, 7.0);
  SoftIronPolar polar;
  ASSERT_TRUE(DecomposeSoftIron(r * p, &polar));
  EXPECT_NEAR(polar.roll_deg, 1.5, 1e-9);
  EXPECT_NEAR(polar.pitch_deg, -2.0, 1e-9);
  EXPECT_NEAR(polar.yaw_deg, 7.0, 1e-9);
  EXPECT_NEAR(polar.scale, p.trace() / 3, 1e-12);
  EXPECT_NEAR(polar.symmetric.trace(), 3.0, 1e-12);
  EXPECT_LE((polar.scale * polar.symmetric - p).norm(), 1e-12);
  // A symmetric S leaves no misalignment.
  ASSERT_TRUE(DecomposeSoftIron(p, &polar));
  EXPECT_LE((polar.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(SoftIronPolarTest, RejectsReflectionAndSingular) {
  SoftIronPolar polar;
  Eigen::Matrix3d refl = Eigen::Matrix3d::Identity();
  refl(1, 1) = -1;
  EXPECT_FALSE(DecomposeSoftIron(refl, &polar));
  EXPECT_FALSE(DecomposeSoftIron(Eigen::Matrix3d::Zero(), &polar));
  Calibration c;
  c.soft_iron = refl;
  std::string text;
  EXPECT_FALSE(ArduPilotParams(c, 1, &text));
  EXPECT_FALSE(Px4Params(c, 0, &text));
}

TEST(CalibrationExportTest, JsonRoundTrip) {
  const Calibration c = RandomCalibration(1);
  Calibration sigma;
  sigma.hard_iron_gauss = Eigen::Vector3d(0.001, 0.002, 0.01);
  CalibrationProvenance p;
  p.method = "ellipse fit on circles";
  p.inputs = {"circles.bag"};
  p.samples = 4000;
  p.field_gauss = 0.21;
  const std::string text = CalibrationExportJson(c, &sigma, p).dump(2);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j.at("source").at("method"), "ellipse fit on circles");
  EXPECT_EQ(j.at("fit").at("samples"), 4000);
  Calibration back, back_sigma;
  ASSERT_EQ(CalibrationFromJson(j, &back, &back_sigma), "");
  EXPECT_DOUBLE_EQ(back_sigma.hard_iron_gauss.z(), 0.01);
  for (const auto& m : RandomRaw(2, 200)) ExpectClose(Navfuse(back, m), Navfuse(c, m), "json");
  // The polar form in the JSON reassembles S.
  const auto& polar = j.at("soft_iron_polar");
  Eigen::Matrix3d sym;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) sym(r, k) = polar.at("symmetric")[r][k].get<double>();
  const auto& mis = polar.at("misalignment_deg");
  const Eigen::Matrix3d rot = RotationFromRpyDeg(mis.at("roll"), mis.at("pitch"), mis.at("yaw"));
  EXPECT_LE((polar.at("scale").get<double>() * rot * sym - c.soft_iron).norm(), 1e-9);
}

TEST(CalibrationExportTest, YamlRoundTrip) {
  const Calibration c = RandomCalibration(3);
  Calibration sigma;
  sigma.x_c_m = 0.15;
  CalibrationProvenance p;
  p.method = "smoother: \"joint\" fit";  // quotes and a colon inside a string
  p.notes = {"z parts held by priors", "a: b"};
  const nlohmann::json j = CalibrationExportJson(c, &sigma, p);
  const std::string yaml = JsonToYaml(j);
  EXPECT_NE(yaml.find("calibration:\n  accel_bias_m_s2: 0.0\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("\n  hard_iron_gauss: ["), std::string::npos) << yaml;
  nlohmann::json back_j;
  Status st = YamlToJson(yaml, &back_j);
  ASSERT_TRUE(st) << st.message();
  EXPECT_EQ(back_j, j);
  Calibration back;
  ASSERT_EQ(CalibrationFromJson(back_j, &back), "");
  for (const auto& m : RandomRaw(4, 200)) ExpectClose(Navfuse(back, m), Navfuse(c, m), "yaml");
  EXPECT_FALSE(YamlToJson("calibration:\nnot a mapping line\n", &back_j));
}

// A second opinion on the YAML from a real YAML parser, where one is installed.
TEST(CalibrationExportTest, YamlReadsWithPyYaml) {
  if (RunCommand("python3 -c 'import yaml' >/dev/null") != 0)
    GTEST_SKIP() << "python3 with PyYAML not installed";
  TempDir dir;
  const nlohmann::json j = CalibrationExportJson(RandomCalibration(5), nullptr, {});
  ASSERT_TRUE(WriteTextFile(dir.File("c.yaml"), JsonToYaml(j)));
  std::string out;
  ASSERT_EQ(RunCommand("python3 -c 'import sys,yaml,json; "
                       "print(json.dumps(yaml.safe_load(open(sys.argv[1]))))' " +
                           dir.File("c.yaml"),
                       &out),
            0)
      << out;
  const nlohmann::json py = nlohmann::json::parse(out);
  const auto& a = py.at("calibration").at("soft_iron");
  const auto& b = j.at("calibration").at("soft_iron");
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a[r][k].get<double>(), b[r][k].get<double>());
}

TEST(Vn100ExportTest, ChecksumMatchesTheManualsExample) {
  // VN-100 user manual, register 23: "$VNRRG,23,1,0,0,0,1,0,0,0,1,0,0,0*73".
  EXPECT_EQ(NmeaChecksum("VNRRG,23,1,0,0,0,1,0,0,0,1,0,0,0"), 0x73);
  EXPECT_EQ(Vn100MagCompensationCommands(Calibration{}).back(), "$VNWNV*57");
}

TEST(Vn100ExportTest, ScriptRoundTripAndChecksums) {
  const Calibration c = RandomCalibration(6);
  const std::string script = Vn100CommandScript(c);
  const auto cmds = Vn100MagCompensationCommands(c);
  ASSERT_EQ(cmds.size(), 2u);
  EXPECT_EQ(script, cmds[0] + "\r\n" + cmds[1] + "\r\n");
  EXPECT_EQ(cmds[0].rfind("$VNWRG,23,", 0), 0u);
  EXPECT_EQ(cmds[0], WithChecksum("$VNWRG,23," + Vn100MagCompensationValues(c)));
  // Every line's checksum, recomputed independently of the writer.
  for (const std::string& cmd : cmds) {
    const size_t star = cmd.find('*');
    ASSERT_NE(star, std::string::npos);
    unsigned x = 0;
    for (size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(cmd[i]);
    EXPECT_EQ(std::stoul(cmd.substr(star + 1), nullptr, 16), x) << cmd;
    EXPECT_EQ(cmd.substr(0, star).find_first_of("eE"), std::string::npos)
        << "no exponents: " << cmd;
  }
  Eigen::Matrix3d cm;
  Eigen::Vector3d b;
  bool wnv = false;
  Status st = ParseVn100CommandScript(script, &cm, &b, &wnv);
  ASSERT_TRUE(st) << st.message();
  EXPECT_TRUE(wnv);
  for (const auto& m : RandomRaw(7, 200)) ExpectClose(cm * (m - b), Navfuse(c, m), "vn100");
  // A corrupted digit is caught by the checksum.
  std::string bad = script;
  bad[12] = bad[12] == '1' ? '2' : '1';
  EXPECT_FALSE(ParseVn100CommandScript(bad, &cm, &b, &wnv));
}

TEST(ArduPilotExportTest, RoundTripAndSigns) {
  const Calibration c = RandomCalibration(8);
  std::string text;
  ASSERT_TRUE(ArduPilotParams(c, 1, &text));
  ArduPilotCompass ap;
  Status st = ParseArduPilotParams(text, 1, &ap);
  ASSERT_TRUE(st) << st.message() << "\n" << text;
  // ArduPilot adds its offsets, in milligauss.
  EXPECT_NEAR(ap.offsets_mgauss.x(), -1000 * c.hard_iron_gauss.x(), 1e-6);
  EXPECT_NEAR(ap.diagonals.sum(), 3.0, 1e-8);
  EXPECT_DOUBLE_EQ(ap.scale_factor, 1.0);
  for (const auto& m : RandomRaw(9, 200)) {
    const Eigen::Vector3d field_mg = ApplyArduPilot(ap, m);
    ExpectClose(ap.navfuse_scale * ap.navfuse_rotation * field_mg / 1000.0, Navfuse(c, m),
                "ardupilot");
  }
  // Misalignment reported in a comment, in degrees.
  EXPECT_NE(text.find("# navfuse: misalignment roll"), std::string::npos);
  // Second compass names.
  ASSERT_TRUE(ArduPilotParams(c, 2, &text));
  EXPECT_NE(text.find("COMPASS_OFS2_X,"), std::string::npos);
  EXPECT_NE(text.find("COMPASS_ODI2_Z,"), std::string::npos);
  ASSERT_TRUE(ParseArduPilotParams(text, 2, &ap));
}

TEST(ArduPilotExportTest, SymmetricSoftIronIsExact) {
  Calibration c;
  c.hard_iron_gauss = Eigen::Vector3d(0.1, -0.05, 0.02);
  c.soft_iron << 1.1, 0.02, 0.0, 0.02, 0.9, 0.01, 0.0, 0.01, 1.0;
  std::string text;
  ASSERT_TRUE(ArduPilotParams(c, 1, &text));
  ArduPilotCompass ap;
  ASSERT_TRUE(ParseArduPilotParams(text, 1, &ap));
  EXPECT_LE((ap.navfuse_rotation - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_NEAR(ap.offdiagonals.x() * ap.navfuse_scale, 0.02, 1e-9);  // ODI_X = S01
  EXPECT_NEAR(ap.offdiagonals.z() * ap.navfuse_scale, 0.01, 1e-9);  // ODI_Z = S12
}

TEST(Px4ExportTest, RoundTrip) {
  const Calibration c = RandomCalibration(10);
  std::string text;
  ASSERT_TRUE(Px4Params(c, 0, &text));
  EXPECT_NE(text.find("1\t1\tCAL_MAG0_XOFF\t"), std::string::npos) << text;
  EXPECT_NE(text.find("CAL_MAG0_ZODIAG"), std::string::npos);
  Px4Mag px4;
  Status st = ParsePx4Params(text, 0, &px4);
  ASSERT_TRUE(st) << st.message();
  EXPECT_NEAR(px4.offsets_gauss.y(), c.hard_iron_gauss.y(), 1e-9);  // PX4 subtracts
  for (const auto& m : RandomRaw(11, 200))
    ExpectClose(px4.navfuse_scale * px4.navfuse_rotation * ApplyPx4(px4, m), Navfuse(c, m), "px4");
}

TEST(MatlabExportTest, MagcalConventionRoundTrip) {
  const Calibration c = RandomCalibration(12);
  const std::string text = MatlabScript(c);
  Eigen::Matrix3d a;
  Eigen::RowVector3d b;
  Status st = ParseMatlabScript(text, &a, &b);
  ASSERT_TRUE(st) << st.message() << "\n" << text;
  // C = (D - b) * A on row vectors.
  for (const auto& m : RandomRaw(13, 200)) {
    const Eigen::RowVector3d row = (m.transpose() - b) * a;
    ExpectClose(row.transpose(), Navfuse(c, m), "matlab");
  }
}

TEST(CalibrationExportTest, WritesAllFiles) {
  TempDir dir;
  std::vector<std::string> written;
  Status st =
      WriteCalibrationExports(RandomCalibration(14), nullptr, {}, dir.path().string(), &written);
  ASSERT_TRUE(st) << st.message();
  ASSERT_EQ(written.size(), 6u);
  for (const char* name : {"calibration.json", "calibration.yaml", "vn100_mag_compensation.txt",
                           "ardupilot.param", "px4.params", "magcal.m"})
    EXPECT_GT(std::filesystem::file_size(dir.File(name)), 50u) << name;
  EXPECT_FALSE(WriteCalibrationExports(Calibration{}, nullptr, {}, dir.File("missing/dir")));
}

// The verdict and the b_z note as comments: every export still parses back to the same numbers.
TEST(CalibrationExportTest, VerdictAndBzCommentsInEveryExport) {
  TempDir dir;
  const Calibration c = RandomCalibration(21);
  CalibrationProvenance p;
  p.verdict = {{"grade", "poor"}, {"summary", "poor: the fit residual is 17.2% # of the field"}};
  p.b_z_note = "from an assumed dip of 68.4 deg (dipole model at 42.34 N -71.09 E), not measured";
  ASSERT_TRUE(WriteCalibrationExports(c, nullptr, p, dir.path().string()));
  const std::string verdict = "calibration verdict: poor: the fit residual is 17.2% # of the field";
  for (const char* name : {"calibration.yaml", "vn100_mag_compensation.txt", "ardupilot.param",
                           "px4.params", "magcal.m"}) {
    const std::string text = Slurp(dir.File(name));
    EXPECT_NE(text.find(verdict), std::string::npos) << name << "\n" << text;
    EXPECT_NE(text.find(p.b_z_note), std::string::npos) << name << "\n" << text;
  }
  const std::string ap = Slurp(dir.File("ardupilot.param"));
  EXPECT_NE(ap.find("# COMPASS_OFS_Z " + p.b_z_note + "\nCOMPASS_OFS_Z,"), std::string::npos) << ap;
  ArduPilotCompass apc;
  ASSERT_TRUE(ParseArduPilotParams(ap, 1, &apc));
  EXPECT_NEAR(apc.offsets_mgauss.z(), -1000 * c.hard_iron_gauss.z(), 1e-3);
  const std::string px4 = Slurp(dir.File("px4.params"));
  EXPECT_NE(px4.find("# CAL_MAG0_ZOFF " + p.b_z_note + "\n1\t1\tCAL_MAG0_ZOFF"), std::string::npos)
      << px4;
  Px4Mag pm;
  ASSERT_TRUE(ParsePx4Params(px4, 0, &pm));
  Eigen::Matrix3d a, cm;
  Eigen::RowVector3d b;
  ASSERT_TRUE(ParseMatlabScript(Slurp(dir.File("magcal.m")), &a, &b));
  EXPECT_NEAR(b.z(), c.hard_iron_gauss.z(), 1e-12);
  Eigen::Vector3d bv;
  bool wnv = false;
  const std::string script = Slurp(dir.File("vn100_mag_compensation.txt"));
  ASSERT_TRUE(ParseVn100CommandScript(script, &cm, &bv, &wnv));
  EXPECT_EQ(GradeOfVerdictComment(script.substr(0, script.find('\r'))), "poor");
  EXPECT_EQ(GradeOfVerdictComment("$VNWNV*57"), "");
  nlohmann::json yaml_j;
  const std::string yaml = Slurp(dir.File("calibration.yaml"));
  const size_t hard = yaml.find("\n  hard_iron_gauss: [");
  ASSERT_NE(hard, std::string::npos) << yaml;
  const std::string line = yaml.substr(hard + 1, yaml.find('\n', hard + 1) - hard - 1);
  EXPECT_NE(line.find("]  # hard_iron_gauss[2] (b_z) " + p.b_z_note), std::string::npos) << line;
  Status st = YamlToJson(yaml, &yaml_j);
  ASSERT_TRUE(st) << st.message() << "\n" << yaml;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir.File("calibration.json")));
  EXPECT_EQ(yaml_j, j);
  EXPECT_EQ(j["verdict"]["grade"], "poor");
  EXPECT_EQ(j["b_z_note"], "hard_iron_gauss[2] (b_z) " + p.b_z_note);
}

// ---- tracks ------------------------------------------------------------------------------

std::vector<Track> DemoTracks() {
  std::vector<Track> tracks;
  const char* names[] = {"GPS", "dead reckoning (baseline)", "smoother"};
  for (int k = 0; k < 3; ++k) {
    Track t;
    t.name = names[k];
    for (int i = 0; i < 50; ++i) {
      TrackPoint p;
      p.time_s = 1711303183.227 + i;
      p.lat_deg = 42.3371 + 1e-4 * i + 1e-6 * k;
      p.lon_deg = -71.0894 + 2e-4 * std::sin(0.1 * i) - 1e-6 * k;
      if (k == 0) p.alt_m = 10.5 + 0.1 * i;
      t.points.push_back(p);
    }
    tracks.push_back(t);
  }
  return tracks;
}

TEST(TrackExportTest, IsoTime) {
  EXPECT_EQ(IsoUtcTime(1711303183.227), "2024-03-24T17:59:43.227Z");
  EXPECT_EQ(IsoUtcTime(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(IsoUtcTime(951782400.0), "2000-02-29T00:00:00.000Z");
  EXPECT_EQ(IsoUtcTime(-0.5), "1969-12-31T23:59:59.500Z");
  EXPECT_EQ(IsoUtcTime(1711303183.9996), "2024-03-24T17:59:44.000Z");
}

TEST(TrackExportTest, GeoJsonParsesBackWithLonLatOrder) {
  const auto tracks = DemoTracks();
  const nlohmann::json j = nlohmann::json::parse(TracksToGeoJson(tracks));
  EXPECT_EQ(j.at("type"), "FeatureCollection");
  ASSERT_EQ(j.at("features").size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const auto& f = j["features"][k];
    EXPECT_EQ(f.at("properties").at("name"), tracks[k].name);
    EXPECT_EQ(f.at("geometry").at("type"), "LineString");
    const auto& coords = f["geometry"]["coordinates"];
    ASSERT_EQ(coords.size(), tracks[k].points.size());
    for (size_t i = 0; i < coords.size(); ++i) {
      EXPECT_NEAR(coords[i][0].get<double>(), tracks[k].points[i].lon_deg, 1e-8);
      EXPECT_NEAR(coords[i][1].get<double>(), tracks[k].points[i].lat_deg, 1e-8);
      EXPECT_EQ(coords[i].size(), k == 0 ? 3u : 2u);
    }
  }
  // A gap makes two lines.
  auto gappy = tracks;
  gappy[2].points[20].lat_deg = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json g = nlohmann::json::parse(TracksToGeoJson(gappy));
  const auto& geom = g["features"][2]["geometry"];
  EXPECT_EQ(geom.at("type"), "MultiLineString");
  ASSERT_EQ(geom.at("coordinates").size(), 2u);
  EXPECT_EQ(geom["coordinates"][0].size(), 20u);
  EXPECT_EQ(geom["coordinates"][1].size(), 29u);
}

// Coordinates at 8 decimals (a millimetre), not a double's binary noise, and the file as
// compact as a JSON library writes it.
TEST(TrackExportTest, GeoJsonCoordinatesAtFixedDecimals) {
  Track t{"GPS",
          {{1711303183.0, 42.337233330000004, -71.08951319, 11.6370000001},
           {1711303184.0, 42.3, -71.0, std::numeric_limits<double>::quiet_NaN()}}};
  const std::string geo = TracksToGeoJson({t});
  EXPECT_NE(geo.find("[[-71.08951319,42.33723333,11.637],[-71.0,42.3]]"), std::string::npos) << geo;
  EXPECT_EQ(geo.find("0000"), std::string::npos) << geo;
  EXPECT_EQ(geo.find(' '), std::string::npos) << geo;
  const nlohmann::json j = nlohmann::json::parse(geo);
  EXPECT_EQ(j["features"][0]["properties"]["time_start"], "2024-03-24T17:59:43.000Z");
  EXPECT_EQ(j["features"][0]["properties"]["points"], 2);
  // No points: an empty MultiLineString.
  const nlohmann::json e = nlohmann::json::parse(TracksToGeoJson({Track{"none", {}}}));
  EXPECT_EQ(e["features"][0]["geometry"]["type"], "MultiLineString");
  EXPECT_TRUE(e["features"][0]["geometry"]["coordinates"].empty());
}

// The most decimals any number in text has.
size_t MostDecimals(const std::string& text) {
  size_t most = 0;
  for (size_t i = 0; i + 1 < text.size(); ++i) {
    if (text[i] != '.' || !std::isdigit(static_cast<unsigned char>(text[i + 1]))) continue;
    size_t n = 0;
    while (i + 1 + n < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1 + n])))
      ++n;
    most = std::max(most, n);
  }
  return most;
}

// Every track format: coordinates at 1e-8 degree, altitudes at a millimetre, times at a
// millisecond, whatever binary noise the doubles carry.
TEST(TrackExportTest, EveryFormatAtFixedDecimals) {
  const std::vector<Track> tracks = {
      Track{"GPS",
            {{1711303183.0000001, 42.337233330000004, -71.08951319000001, 11.6370000001},
             {1711303184.1234567, 42.30000000000001, -71.0, 10.299999999999999}}}};
  const std::pair<const char*, std::string> files[] = {{"geojson", TracksToGeoJson(tracks)},
                                                       {"kml", TracksToKml(tracks, "t")},
                                                       {"gpx", TracksToGpx(tracks, "t")},
                                                       {"csv", TracksToCsv(tracks)}};
  for (const auto& [name, text] : files) {
    EXPECT_LE(MostDecimals(text), 8u) << name << "\n" << text;
    EXPECT_NE(text.find("42.33723333"), std::string::npos) << name << "\n" << text;
    EXPECT_NE(text.find("-71.08951319"), std::string::npos) << name << "\n" << text;
    EXPECT_NE(text.find("11.637"), std::string::npos) << name << "\n" << text;
    EXPECT_NE(text.find("10.3"), std::string::npos) << name << "\n" << text;
    EXPECT_EQ(text.find("10.29"), std::string::npos) << name << "\n" << text;
    EXPECT_EQ(text.find("0000001"), std::string::npos) << name << "\n" << text;
  }
}

TEST(TrackExportTest, GpxValidatesAgainstGpx11Schema) {
  if (!HaveTool("xmllint")) GTEST_SKIP() << "xmllint not installed (Debian libxml2-utils)";
  TempDir dir;
  auto tracks = DemoTracks();
  tracks[1].points[10].lon_deg = std::numeric_limits<double>::quiet_NaN();  // two segments
  const std::string gpx = TracksToGpx(tracks, "navfuse test");
  ASSERT_TRUE(WriteTextFile(dir.File("t.gpx"), gpx));
  const std::string xsd = SourcePath("datasets/testdata/gpx/gpx11_subset.xsd");
  std::string out;
  EXPECT_EQ(RunCommand("xmllint --noout --nonet --schema " + xsd + " " + dir.File("t.gpx"), &out),
            0)
      << out;
  EXPECT_NE(out.find("validates"), std::string::npos) << out;
  EXPECT_EQ(std::count(gpx.begin(), gpx.end(), '\n') > 150, true);
  size_t segs = 0;
  for (size_t pos = 0; (pos = gpx.find("<trkseg>", pos)) != std::string::npos; ++pos) ++segs;
  EXPECT_EQ(segs, 4u);
  EXPECT_NE(gpx.find("<time>2024-03-24T17:59:43.227Z</time>"), std::string::npos);
  // The schema is live: an out-of-range latitude fails it.
  std::string bad = gpx;
  bad.replace(bad.find("lat=\"") + 5, 2, "142");
  ASSERT_TRUE(WriteTextFile(dir.File("bad.gpx"), bad));
  EXPECT_NE(RunCommand("xmllint --noout --nonet --schema " + xsd + " " + dir.File("bad.gpx")), 0);
}

// Our own reader of KML coordinates: every <coordinates> block of every Placemark.
std::vector<std::vector<Eigen::Vector2d>> ReadKmlLines(const std::string& kml) {
  std::vector<std::vector<Eigen::Vector2d>> lines;
  const std::regex block("<coordinates>([^<]*)</coordinates>");
  for (auto it = std::sregex_iterator(kml.begin(), kml.end(), block); it != std::sregex_iterator();
       ++it) {
    std::vector<Eigen::Vector2d> pts;
    std::istringstream in((*it)[1].str());
    std::string tuple;
    while (in >> tuple) {
      double lon = 0, lat = 0;
      if (std::sscanf(tuple.c_str(), "%lf,%lf", &lon, &lat) == 2) pts.push_back({lon, lat});
    }
    lines.push_back(pts);
  }
  return lines;
}

TEST(TrackExportTest, KmlWellFormedAndReadable) {
  const auto tracks = DemoTracks();
  const std::string kml = TracksToKml(tracks, "navfuse <test> & tracks");
  const auto lines = ReadKmlLines(kml);
  ASSERT_EQ(lines.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    ASSERT_EQ(lines[k].size(), tracks[k].points.size());
    EXPECT_NEAR(lines[k][7].x(), tracks[k].points[7].lon_deg, 1e-8);
    EXPECT_NEAR(lines[k][7].y(), tracks[k].points[7].lat_deg, 1e-8);
  }
  EXPECT_NE(kml.find("<name>dead reckoning (baseline)</name>"), std::string::npos);
  TempDir dir;
  ASSERT_TRUE(WriteTextFile(dir.File("t.kml"), kml));
  if (HaveTool("xmllint")) {
    std::string out;
    EXPECT_EQ(RunCommand("xmllint --noout --nonet " + dir.File("t.kml"), &out), 0) << out;
  }
  // A second reader: Python's ElementTree with the KML 2.2 namespace, where python3 exists.
  if (HaveTool("python3")) {
    const std::string py =
        "import sys, xml.etree.ElementTree as E; ns={'k':'http://www.opengis.net/kml/2.2'}; "
        "d=E.parse(sys.argv[1]).getroot().find('k:Document', ns); "
        "print(';'.join(p.find('k:name', ns).text + '=' + "
        "str(len(p.find('.//k:coordinates', ns).text.split())) for p in d.findall('k:Placemark', "
        "ns)))";
    std::string out;
    ASSERT_EQ(RunCommand("python3 -c \"" + py + "\" " + dir.File("t.kml"), &out), 0) << out;
    EXPECT_EQ(out, "GPS=50;dead reckoning (baseline)=50;smoother=50\n");
  }
}

TEST(TrackExportTest, WritesFilesAndCsv) {
  TempDir dir;
  std::vector<std::string> written;
  ASSERT_TRUE(WriteTrackExports(DemoTracks(), dir.path().string(), &written));
  EXPECT_EQ(written.size(), 4u);
  const std::string csv = Slurp(dir.File("tracks.csv"));
  EXPECT_EQ(csv.rfind("track,time_s,lat_deg,lon_deg,alt_m\n", 0), 0u);
  EXPECT_NE(csv.find("\nGPS,1711303183.227,42.33710000,-71.08940000,10.500\n"), std::string::npos)
      << csv.substr(0, 200);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 151);
}

TEST(TrackExportTest, FromTrajectory) {
  Trajectory t;
  t.rows.resize(2);
  t.rows[1].time_s = 5;
  t.rows[1].lat_deg = 42;
  t.rows[1].lon_deg = -71;
  const Track track = TrackFromTrajectory("smoother", t);
  ASSERT_EQ(track.points.size(), 2u);
  EXPECT_EQ(track.points[1].lon_deg, -71);
  EXPECT_TRUE(std::isnan(track.points[1].alt_m));
}

}  // namespace
}  // namespace navfuse
