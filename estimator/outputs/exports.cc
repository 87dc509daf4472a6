#include "estimator/outputs/exports.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "drivers/sentences.h"
#include "estimator/common/numeric.h"
#include "estimator/outputs/summary.h"
#include "estimator/outputs/svg_plot.h"

namespace navfuse {
namespace {

constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kDegToRad = kPi / 180.0;

// Fixed-point text (no exponent: the VN-100 and xsd:decimal want plain decimals).
void AddFixed(std::string* s, double v, int decimals) {
  AppendFixed(s, v == 0 ? 0.0 : v, decimals);  // no "-0.000"
}
std::string Fixed(double v, int decimals) {
  std::string s;
  AddFixed(&s, v, decimals);
  return s;
}
// Shortest text that reads back to the same double ("0.03", not "0.029999999999999999").
std::string Exact(double v) {
  if (v == 0) v = 0;  // no "-0"
  std::string s;
  for (int digits = 15; digits <= 17; ++digits) {
    s.clear();
    AppendGeneral(&s, v, digits);
    if (std::strtod(s.c_str(), nullptr) == v) break;
  }
  return s;
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::string Trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

bool ParseDouble(const std::string& s, double* v) {
  std::string t = Trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(*v);
}

std::vector<std::string> SplitAny(const std::string& s, const std::string& seps) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (seps.find(ch) != std::string::npos) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

nlohmann::json MatJson(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

// The comment lines ArduPilot and PX4 files carry for the part of S they cannot hold.
std::string PolarComments(const SoftIronPolar& polar) {
  std::string s;
  s += "# navfuse: soft iron S = k R M with M the symmetric matrix written here (trace 3).\n";
  s += "# navfuse: S (m - b) = k R (this tool's corrected field), so heading is unchanged when\n";
  s += "# navfuse: the misalignment R is small or is set as the compass orientation separately.\n";
  s += "# navfuse_scale_k " + Exact(polar.scale) + "\n";
  s += "# navfuse_misalignment_rpy_deg " + Exact(polar.roll_deg) + " " + Exact(polar.pitch_deg) +
       " " + Exact(polar.yaw_deg) + "\n";
  return s;
}

// Reads the navfuse comment lines back (absent: k = 1, R = I).
void ParsePolarComments(const std::vector<std::string>& lines, double* k, Eigen::Matrix3d* r) {
  *k = 1.0;
  *r = Eigen::Matrix3d::Identity();
  for (const std::string& line : lines) {
    auto words = SplitAny(line, " \t#");
    if (words.size() == 2 && words[0] == "navfuse_scale_k") ParseDouble(words[1], k);
    if (words.size() == 4 && words[0] == "navfuse_misalignment_rpy_deg") {
      double rpy[3];
      if (ParseDouble(words[1], &rpy[0]) && ParseDouble(words[2], &rpy[1]) &&
          ParseDouble(words[3], &rpy[2]))
        *r = RotationFromRpyDeg(rpy[0], rpy[1], rpy[2]);
    }
  }
}

void EmitYaml(const nlohmann::json& j, int indent, std::string* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string key = it.key();
    bool plain =
        !key.empty() && (std::isalpha(static_cast<unsigned char>(key[0])) || key[0] == '_');
    for (char ch : key)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) plain = false;
    out->append(indent, ' ');
    *out += plain ? key : nlohmann::json(key).dump();
    *out += ":";
    if (it.value().is_object() && !it.value().empty()) {
      *out += "\n";
      EmitYaml(it.value(), indent + 2, out);
    } else {
      // JSON's flow values (numbers, "strings", [..], null, true) are YAML flow values too.
      *out += " " + it.value().dump() + "\n";
    }
  }
}

bool IsGap(const TrackPoint& p) { return !std::isfinite(p.lat_deg) || !std::isfinite(p.lon_deg); }

// Runs of consecutive valid points.
std::vector<std::vector<TrackPoint>> Segments(const Track& t) {
  std::vector<std::vector<TrackPoint>> segs;
  std::vector<TrackPoint> cur;
  for (const TrackPoint& p : t.points) {
    if (IsGap(p)) {
      if (!cur.empty()) segs.push_back(std::move(cur));
      cur.clear();
    } else {
      cur.push_back(p);
    }
  }
  if (!cur.empty()) segs.push_back(std::move(cur));
  return segs;
}

// GPX's longitudeType is [-180, 180).
// "# text\n" (prefix "# " or "% "), nothing for empty text.
std::string CommentLine(const std::string& prefix, const std::string& text) {
  return text.empty() ? std::string() : prefix + text + "\n";
}

// value with a YAML comment after a space outside JSON quotes removed.
std::string StripYamlComment(const std::string& value) {
  bool quoted = false;
  for (size_t i = 0; i < value.size(); ++i) {
    if (value[i] == '"' && (i == 0 || value[i - 1] != '\\')) quoted = !quoted;
    if (!quoted && value[i] == '#' && i > 0 && value[i - 1] == ' ') return Trim(value.substr(0, i));
  }
  return value;
}

// The YAML of an export: the verdict as a header comment, the b_z note after the hard iron.
std::string CalibrationYaml(const nlohmann::json& j, const ExportNotes& notes) {
  std::string yaml = JsonToYaml(j);
  const std::string key = "hard_iron_gauss: ";
  const size_t at = yaml.find("\n  " + key);
  if (!notes.b_z.empty() && at != std::string::npos) {
    const size_t end = yaml.find('\n', at + 1);
    yaml.insert(end, "  # hard_iron_gauss[2] (b_z) " + notes.b_z);
  }
  return "# navfuse calibration (same content as calibration.json)\n" +
         CommentLine("# ", notes.verdict.empty() ? "" : VerdictComment(notes.verdict)) + yaml;
}

double WrapLon(double lon) {
  double w = std::fmod(lon + 180.0, 360.0);
  if (w < 0) w += 360.0;
  return w - 180.0;
}

}  // namespace

// ---- polar decomposition ---------------------------------------------------------------------

Eigen::Matrix3d RotationFromRpyDeg(double roll_deg, double pitch_deg, double yaw_deg) {
  const double r = roll_deg * kDegToRad, p = pitch_deg * kDegToRad, y = yaw_deg * kDegToRad;
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  return rz * ry * rx;
}

Status DecomposeSoftIron(const Eigen::Matrix3d& s, SoftIronPolar* polar) {
  if (!s.allFinite()) return Status::Error("soft iron matrix has non-finite entries");
  const double det = s.determinant();
  if (!(det > 1e-12 * std::pow(s.norm(), 3)))
    return Status::Error("soft iron matrix is singular or a reflection (det " + Exact(det) +
                         "): it has no rotation + symmetric form for ArduPilot/PX4");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d u = svd.matrixU(), v = svd.matrixV();
  polar->rotation = u * v.transpose();  // det +1 since det S > 0
  Eigen::Matrix3d p = v * svd.singularValues().asDiagonal() * v.transpose();
  p = 0.5 * (p + p.transpose());
  polar->scale = p.trace() / 3.0;
  polar->symmetric = p / polar->scale;
  const Eigen::Matrix3d& r = polar->rotation;
  polar->pitch_deg = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)) * kRadToDeg;
  polar->roll_deg = std::atan2(r(2, 1), r(2, 2)) * kRadToDeg;
  polar->yaw_deg = std::atan2(r(1, 0), r(0, 0)) * kRadToDeg;
  polar->roll_deg += 0.0, polar->pitch_deg += 0.0, polar->yaw_deg += 0.0;  // -0 -> 0
  return Status::Ok();
}

// ---- comments ----------------------------------------------------------------------------

ExportNotes ExportNotesOf(const CalibrationProvenance& p) {
  ExportNotes n;
  if (p.verdict.is_object() && p.verdict.contains("summary"))
    n.verdict = p.verdict["summary"].get<std::string>();
  n.b_z = p.b_z_note;
  return n;
}

std::string VerdictComment(const std::string& summary) { return "calibration verdict: " + summary; }

std::string GradeOfVerdictComment(const std::string& line) {
  const std::string key = "calibration verdict: ";
  const size_t at = line.find(key);
  if (at == std::string::npos || line.find_first_not_of("#%/ ") < at) return "";
  const std::string rest = line.substr(at + key.size());
  return rest.substr(0, rest.find(':'));
}

// ---- JSON / YAML -----------------------------------------------------------------------------

nlohmann::json CalibrationExportJson(const Calibration& c, const Calibration* sigma,
                                     const CalibrationProvenance& p) {
  nlohmann::json j;
  j["format"] = "navfuse calibration 1";
  j["convention"] =
      "corrected = soft_iron * (raw - hard_iron_gauss); raw in gauss, body frame x forward, "
      "y right, z down; sigma is 1-sigma";
  j["calibration"] = CalibrationToJson(c, sigma);
  j["fit"] = {{"samples", p.samples},
              {"field_gauss", JsonNumber(p.field_gauss)},
              {"residual_rms_gauss", JsonNumber(p.residual_rms_gauss)},
              {"heading_sweep_turns", JsonNumber(p.heading_sweep_turns)},
              {"sigma_method", p.sigma_method}};
  j["source"] = {{"method", p.method},
                 {"inputs", p.inputs},
                 {"t_begin_s", JsonNumber(p.t_begin_s)},
                 {"t_end_s", JsonNumber(p.t_end_s)},
                 {"notes", p.notes}};
  SoftIronPolar polar;
  if (DecomposeSoftIron(c.soft_iron, &polar)) {
    j["soft_iron_polar"] = {
        {"convention", "soft_iron = scale * R * symmetric, R = Rz(yaw) Ry(pitch) Rx(roll)"},
        {"scale", polar.scale},
        {"symmetric", MatJson(polar.symmetric)},
        {"misalignment_deg",
         {{"roll", polar.roll_deg}, {"pitch", polar.pitch_deg}, {"yaw", polar.yaw_deg}}}};
  } else {
    j["soft_iron_polar"] = nullptr;
  }
  if (!p.verdict.is_null()) j["verdict"] = p.verdict;
  if (!p.b_z_note.empty()) j["b_z_note"] = "hard_iron_gauss[2] (b_z) " + p.b_z_note;
  return j;
}

std::string JsonToYaml(const nlohmann::json& j) {
  std::string out;
  if (j.is_object()) {
    EmitYaml(j, 0, &out);
  } else {
    out = j.dump() + "\n";
  }
  return out;
}

Status YamlToJson(const std::string& text, nlohmann::json* j) {
  *j = nlohmann::json::object();
  struct Level {
    int indent;
    nlohmann::json* node;
  };
  std::vector<Level> stack{{-1, j}};
  int line_no = 0;
  bool expect_child = false;
  for (const std::string& raw : SplitLines(text)) {
    ++line_no;
    std::string t = Trim(raw);
    if (t.empty() || t[0] == '#' || t == "---") continue;
    t = StripYamlComment(t);
    const int indent = static_cast<int>(raw.find_first_not_of(' '));
    const auto where = [&] { return "YAML line " + std::to_string(line_no); };
    if (expect_child) {
      if (indent <= stack.back().indent)
        return Status::Error(where() + ": expected an indented mapping");
      stack.back().indent = indent;
      expect_child = false;
    }
    while (indent < stack.back().indent) stack.pop_back();
    if (indent != stack.back().indent && stack.size() > 1)
      return Status::Error(where() + ": inconsistent indentation");
    if (stack.size() == 1) stack.back().indent = indent;
    // key: plain or JSON-quoted
    std::string key, rest;
    if (t[0] == '"') {
      size_t close = 1;
      while (close < t.size() && (t[close] != '"' || t[close - 1] == '\\')) ++close;
      if (close >= t.size()) return Status::Error(where() + ": unterminated key");
      try {
        key = nlohmann::json::parse(t.substr(0, close + 1)).get<std::string>();
      } catch (const nlohmann::json::exception&) {
        return Status::Error(where() + ": bad quoted key");
      }
      rest = t.substr(close + 1);
    } else {
      size_t colon = t.find(':');
      if (colon == std::string::npos) return Status::Error(where() + ": no 'key:'");
      key = t.substr(0, colon);
      rest = t.substr(colon);
    }
    if (rest.empty() || rest[0] != ':') return Status::Error(where() + ": no ':' after the key");
    rest = Trim(rest.substr(1));
    nlohmann::json& parent = *stack.back().node;
    if (rest.empty()) {
      parent[key] = nlohmann::json::object();
      stack.push_back({indent + 1, &parent[key]});  // real indent set by the first child
      expect_child = true;
    } else {
      try {
        parent[key] = nlohmann::json::parse(rest);
      } catch (const nlohmann::json::exception&) {
        return Status::Error(where() + ": value is not in the flow form navfuse writes: " + rest);
      }
    }
  }
  return Status::Ok();
}

// ---- VN-100 ------------------------------------------------------------------------------

std::string Vn100MagCompensationValues(const Calibration& c) {
  std::string v;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) v += Fixed(c.soft_iron(r, k), 8) + ",";
  for (int i = 0; i < 3; ++i) v += Fixed(c.hard_iron_gauss[i], 8) + (i < 2 ? "," : "");
  return v;
}

std::vector<std::string> Vn100MagCompensationCommands(const Calibration& c) {
  return {WithChecksum("$VNWRG,23," + Vn100MagCompensationValues(c)), WithChecksum("$VNWNV")};
}

std::string Vn100CommandScript(const Calibration& c, const ExportNotes& notes) {
  std::string s;
  if (!notes.verdict.empty()) s += "# " + VerdictComment(notes.verdict) + "\r\n";
  if (!notes.b_z.empty()) s += "# B2 (b_z) " + notes.b_z + "\r\n";
  for (const std::string& cmd : Vn100MagCompensationCommands(c)) s += cmd + "\r\n";
  return s;
}

Status ParseVn100CommandScript(const std::string& text, Eigen::Matrix3d* c, Eigen::Vector3d* b,
                               bool* has_write_settings) {
  bool found = false;
  *has_write_settings = false;
  int line_no = 0;
  for (const std::string& raw : SplitLines(text)) {
    ++line_no;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#' || line[0] == '%' || line.rfind("//", 0) == 0) continue;
    const std::string where = "VN-100 script line " + std::to_string(line_no);
    size_t star = line.rfind('*');
    if (line[0] != '$' || star == std::string::npos || star + 3 != line.size())
      return Status::Error(where + ": not a $...*CS sentence");
    const std::string body = line.substr(1, star - 1);
    unsigned cs = 0;
    if (std::sscanf(line.c_str() + star + 1, "%2x", &cs) != 1 || cs != NmeaChecksum(body))
      return Status::Error(where + ": bad checksum");
    auto fields = SplitAny(body, ",");
    if (fields.empty()) return Status::Error(where + ": empty command");
    if (fields[0] == "VNWNV") {
      *has_write_settings = true;
    } else if (fields[0] == "VNWRG" && fields.size() >= 2 && fields[1] == "23") {
      if (fields.size() != 14) return Status::Error(where + ": register 23 needs 12 values");
      double v[12];
      for (int i = 0; i < 12; ++i)
        if (!ParseDouble(fields[2 + i], &v[i])) return Status::Error(where + ": bad number");
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) (*c)(r, k) = v[3 * r + k];
      *b = Eigen::Vector3d(v[9], v[10], v[11]);
      found = true;
    }
  }
  if (!found) return Status::Error("VN-100 script: no $VNWRG,23 command");
  return Status::Ok();
}

// ---- ArduPilot ---------------------------------------------------------------------------

namespace {
std::string ArduPilotName(const std::string& stem, int index, char axis) {
  // COMPASS_OFS_X, COMPASS_OFS2_X, COMPASS_OFS3_X
  return "COMPASS_" + stem + (index > 1 ? std::to_string(index) : "") + "_" + axis;
}
std::string ArduPilotScaleName(int index) {
  return "COMPASS_SCALE" + (index > 1 ? std::to_string(index) : std::string());
}
}  // namespace

Status ArduPilotParams(const Calibration& c, int index, std::string* text,
                       const ExportNotes& notes) {
  if (index < 1 || index > 3) return Status::Error("ArduPilot compass index must be 1, 2 or 3");
  SoftIronPolar polar;
  Status st = DecomposeSoftIron(c.soft_iron, &polar);
  if (!st) return st;
  const Eigen::Matrix3d& m = polar.symmetric;
  const Eigen::Vector3d ofs = -1000.0 * c.hard_iron_gauss;  // ArduPilot adds offsets, mG
  std::string s;
  s += "# navfuse magnetometer calibration for ArduPilot (Mission Planner .param format)\n";
  s += "# ArduPilot: field = M * (raw + OFS), milligauss; OFS = -hard iron.\n";
  s += CommentLine("# ", notes.verdict.empty() ? "" : VerdictComment(notes.verdict));
  s += PolarComments(polar);
  s += "# navfuse: misalignment roll " + Fixed(polar.roll_deg, 3) + " deg, pitch " +
       Fixed(polar.pitch_deg, 3) + " deg, yaw " + Fixed(polar.yaw_deg, 3) +
       " deg (not applied here)\n";
  const char axes[3] = {'X', 'Y', 'Z'};
  for (int i = 0; i < 3; ++i) {
    const std::string name = ArduPilotName("OFS", index, axes[i]);
    if (i == 2) s += CommentLine("# " + name + " ", notes.b_z);
    s += name + "," + Fixed(ofs[i], 6) + "\n";
  }
  for (int i = 0; i < 3; ++i)
    s += ArduPilotName("DIA", index, axes[i]) + "," + Fixed(m(i, i), 9) + "\n";
  s += ArduPilotName("ODI", index, 'X') + "," + Fixed(m(0, 1), 9) + "\n";
  s += ArduPilotName("ODI", index, 'Y') + "," + Fixed(m(0, 2), 9) + "\n";
  s += ArduPilotName("ODI", index, 'Z') + "," + Fixed(m(1, 2), 9) + "\n";
  // A stale scale factor from an earlier calibration would scale this one.
  s += ArduPilotScaleName(index) + ",1.0\n";
  *text = s;
  return Status::Ok();
}

Status ParseArduPilotParams(const std::string& text, int index, ArduPilotCompass* out) {
  const auto lines = SplitLines(text);
  ParsePolarComments(lines, &out->navfuse_scale, &out->navfuse_rotation);
  const char axes[3] = {'X', 'Y', 'Z'};
  int found = 0, line_no = 0;
  for (const std::string& raw : lines) {
    ++line_no;
    std::string line = raw.substr(0, raw.find('#'));
    if (Trim(line).empty()) continue;
    auto f = SplitAny(line, ", \t");
    double v = 0;
    if (f.size() != 2 || !ParseDouble(f[1], &v))
      return Status::Error("ArduPilot .param line " + std::to_string(line_no) +
                           ": expected NAME,VALUE");
    for (int i = 0; i < 3; ++i) {
      if (f[0] == ArduPilotName("OFS", index, axes[i])) out->offsets_mgauss[i] = v, ++found;
      if (f[0] == ArduPilotName("DIA", index, axes[i])) out->diagonals[i] = v, ++found;
      if (f[0] == ArduPilotName("ODI", index, axes[i])) out->offdiagonals[i] = v, ++found;
    }
    if (f[0] == ArduPilotScaleName(index)) out->scale_factor = v;
  }
  if (found != 9) return Status::Error("ArduPilot .param: missing COMPASS_OFS/DIA/ODI values");
  return Status::Ok();
}

Eigen::Vector3d ApplyArduPilot(const ArduPilotCompass& p, const Eigen::Vector3d& raw_gauss) {
  Eigen::Vector3d mag = 1000.0 * raw_gauss + p.offsets_mgauss;
  // ArduPilot ignores COMPASS_SCALE outside [1/1.5, 1.5] (Compass::have_scale_factor).
  if (p.scale_factor >= 1.0 / 1.5 && p.scale_factor <= 1.5) mag *= p.scale_factor;
  Eigen::Matrix3d m;
  const Eigen::Vector3d &d = p.diagonals, &o = p.offdiagonals;
  m << d.x(), o.x(), o.y(), o.x(), d.y(), o.z(), o.y(), o.z(), d.z();
  return m * mag;
}

// ---- PX4 ---------------------------------------------------------------------------------

namespace {
std::string Px4Name(int index, const std::string& suffix) {
  return "CAL_MAG" + std::to_string(index) + "_" + suffix;
}
}  // namespace

Status Px4Params(const Calibration& c, int index, std::string* text, const ExportNotes& notes) {
  if (index < 0 || index > 3) return Status::Error("PX4 magnetometer index must be 0..3");
  SoftIronPolar polar;
  Status st = DecomposeSoftIron(c.soft_iron, &polar);
  if (!st) return st;
  const Eigen::Matrix3d& m = polar.symmetric;
  std::string s;
  s += "# Onboard parameters for Vehicle 1\n";
  s += "#\n";
  s += "# navfuse magnetometer calibration for PX4 (QGroundControl parameter file)\n";
  s += "# PX4: corrected = Scale * (raw - OFF), gauss. Set CAL_MAG" + std::to_string(index) +
       "_ID to your sensor's device id before loading.\n";
  s += CommentLine("# ", notes.verdict.empty() ? "" : VerdictComment(notes.verdict));
  s += PolarComments(polar);
  s += "#\n";
  s += "# Vehicle-Id\tComponent-Id\tName\tValue\tType\n";
  auto row = [&](const std::string& name, double v) {
    s += "1\t1\t" + Px4Name(index, name) + "\t" + Fixed(v, 9) + "\t9\n";  // 9: REAL32
  };
  const char* axes[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    if (i == 2) s += CommentLine("# " + Px4Name(index, "ZOFF") + " ", notes.b_z);
    row(std::string(axes[i]) + "OFF", c.hard_iron_gauss[i]);
  }
  for (int i = 0; i < 3; ++i) row(std::string(axes[i]) + "SCALE", m(i, i));
  row("XODIAG", m(0, 1));
  row("YODIAG", m(0, 2));
  row("ZODIAG", m(1, 2));
  *text = s;
  return Status::Ok();
}

Status ParsePx4Params(const std::string& text, int index, Px4Mag* out) {
  const auto lines = SplitLines(text);
  ParsePolarComments(lines, &out->navfuse_scale, &out->navfuse_rotation);
  const char* axes[3] = {"X", "Y", "Z"};
  int found = 0, line_no = 0;
  for (const std::string& raw : lines) {
    ++line_no;
    if (Trim(raw).empty() || Trim(raw)[0] == '#') continue;
    auto f = SplitAny(raw, "\t");
    double v = 0;
    if (f.size() != 5 || !ParseDouble(f[3], &v))
      return Status::Error("PX4 params line " + std::to_string(line_no) +
                           ": expected 5 tab-separated fields");
    const std::string name = Trim(f[2]);
    for (int i = 0; i < 3; ++i) {
      if (name == Px4Name(index, std::string(axes[i]) + "OFF")) out->offsets_gauss[i] = v, ++found;
      if (name == Px4Name(index, std::string(axes[i]) + "SCALE")) out->scale[i] = v, ++found;
      if (name == Px4Name(index, std::string(axes[i]) + "ODIAG")) out->offdiagonal[i] = v, ++found;
    }
  }
  if (found != 9) return Status::Error("PX4 params: missing CAL_MAG OFF/SCALE/ODIAG values");
  return Status::Ok();
}

Eigen::Vector3d ApplyPx4(const Px4Mag& p, const Eigen::Vector3d& raw_gauss) {
  Eigen::Matrix3d m;
  const Eigen::Vector3d &d = p.scale, &o = p.offdiagonal;
  m << d.x(), o.x(), o.y(), o.x(), d.y(), o.z(), o.y(), o.z(), d.z();
  return m * (raw_gauss - p.offsets_gauss);
}

// ---- MATLAB ------------------------------------------------------------------------------

std::string MatlabScript(const Calibration& c, const ExportNotes& notes) {
  const Eigen::Matrix3d a = c.soft_iron.transpose();
  const Eigen::Vector3d& b = c.hard_iron_gauss;
  std::string s;
  s += "% navfuse magnetometer calibration in the convention of MATLAB's magcal:\n";
  s += "%   C = (D - b) * A   D: N-by-3 raw samples (one per row), gauss; C: corrected.\n";
  s += "% navfuse writes corrected = S * (m - b) for column vectors m, so A = S' (transposed).\n";
  s += CommentLine("% ", notes.verdict.empty() ? "" : VerdictComment(notes.verdict));
  s += "A = [";
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) s += Exact(a(r, k)) + (k < 2 ? " " : "");
    s += r < 2 ? "; " : "";
  }
  s += "];\n";
  s += CommentLine("% b(3) (b_z) ", notes.b_z);
  s += "b = [" + Exact(b.x()) + " " + Exact(b.y()) + " " + Exact(b.z()) + "];\n";
  return s;
}

Status ParseMatlabScript(const std::string& text, Eigen::Matrix3d* a, Eigen::RowVector3d* b) {
  auto numbers = [&](const std::string& var, std::vector<double>* out) -> bool {
    for (const std::string& raw : SplitLines(text)) {
      std::string line = Trim(raw.substr(0, raw.find('%')));
      if (line.rfind(var, 0) != 0) continue;
      std::string rest = Trim(line.substr(var.size()));
      if (rest.empty() || rest[0] != '=') continue;
      size_t open = rest.find('['), close = rest.find(']');
      if (open == std::string::npos || close == std::string::npos) return false;
      out->clear();
      for (const std::string& w : SplitAny(rest.substr(open + 1, close - open - 1), " ,;\t")) {
        double v;
        if (!ParseDouble(w, &v)) return false;
        out->push_back(v);
      }
      return true;
    }
    return false;
  };
  std::vector<double> av, bv;
  if (!numbers("A", &av) || av.size() != 9) return Status::Error("MATLAB script: no 3x3 A");
  if (!numbers("b", &bv) || bv.size() != 3) return Status::Error("MATLAB script: no 1x3 b");
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) (*a)(r, k) = av[3 * r + k];  // MATLAB rows are separated by ';'
  *b << bv[0], bv[1], bv[2];
  return Status::Ok();
}

// ---- files -------------------------------------------------------------------------------

Status WriteCalibrationExports(const Calibration& c, const Calibration* sigma,
                               const CalibrationProvenance& p, const std::string& out_dir,
                               std::vector<std::string>* written) {
  const nlohmann::json j = CalibrationExportJson(c, sigma, p);
  const ExportNotes notes = ExportNotesOf(p);
  std::vector<std::pair<std::string, std::string>> files;
  files.push_back({"calibration.json", j.dump(2) + "\n"});
  files.push_back({"calibration.yaml", CalibrationYaml(j, notes)});
  files.push_back({"vn100_mag_compensation.txt", Vn100CommandScript(c, notes)});
  std::string text;
  Status st = ArduPilotParams(c, 1, &text, notes);
  if (!st) return Status::Error("ardupilot.param: " + st.message());
  files.push_back({"ardupilot.param", text});
  st = Px4Params(c, 0, &text, notes);
  if (!st) return Status::Error("px4.params: " + st.message());
  files.push_back({"px4.params", text});
  files.push_back({"magcal.m", MatlabScript(c, notes)});
  for (const auto& [name, content] : files) {
    const std::string path = out_dir + "/" + name;
    Status w = WriteTextFile(path, content);
    if (!w) return w;
    if (written) written->push_back(path);
  }
  return Status::Ok();
}

// ---- trajectories ------------------------------------------------------------------------

namespace {

// Appends n as exactly width digits (n >= 0, below 10^width).
void AppendDigits(std::string* s, long long n, int width) {
  char buf[20];
  for (int i = width - 1; i >= 0; --i, n /= 10) buf[i] = static_cast<char>('0' + n % 10);
  s->append(buf, width);
}

// IsoUtcTime appended to s.
void AppendIsoUtcTime(std::string* s, double unix_s) {
  if (!std::isfinite(unix_s)) return;
  const long long ms_total = std::llround(unix_s * 1000.0);
  long long secs = ms_total / 1000, ms = ms_total % 1000;
  if (ms < 0) ms += 1000, secs -= 1;
  long long days = secs / 86400, sod = secs % 86400;
  if (sod < 0) sod += 86400, days -= 1;
  // Civil date from days since 1970-01-01 (Hinnant's algorithm).
  const long long z = days + 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const long long doe = z - era * 146097;
  const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  long long y = yoe + era * 400;
  const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long long mp = (5 * doy + 2) / 153;
  const long long d = doy - (153 * mp + 2) / 5 + 1;
  const long long m = mp < 10 ? mp + 3 : mp - 9;
  if (m <= 2) ++y;
  if (y < 0 || y > 9999) {  // beyond xsd:dateTime's four-digit years: as printf's %04lld
    char buf[32];
    std::snprintf(buf, sizeof buf, "%04lld", y);
    *s += buf;
  } else {
    AppendDigits(s, y, 4);
  }
  const long long fields[] = {m, d, sod / 3600, (sod / 60) % 60, sod % 60};
  const char separators[] = {'-', '-', 'T', ':', ':'};
  for (int i = 0; i < 5; ++i) {
    *s += separators[i];
    AppendDigits(s, fields[i], 2);
  }
  *s += '.';
  AppendDigits(s, ms, 3);
  *s += 'Z';
}

// A GeoJSON coordinate: fixed decimals without trailing zeros, at least one decimal kept
// ("-71.0", as a JSON library writes a whole double).
void AppendJsonFixed(std::string* s, double v, int decimals) {
  const size_t at = s->size();
  AppendFixed(s, v, decimals);
  const size_t point = s->find('.', at);
  if (point == std::string::npos) return;
  size_t end = s->size();
  while (end > point + 2 && (*s)[end - 1] == '0') --end;
  s->resize(end);
}

}  // namespace

std::string IsoUtcTime(double unix_s) {
  std::string s;
  AppendIsoUtcTime(&s, unix_s);
  return s;
}

Track TrackFromTrajectory(const std::string& name, const Trajectory& t) {
  Track track;
  track.name = name;
  track.points.reserve(t.rows.size());
  for (const TrajectoryRow& r : t.rows) track.points.push_back({r.time_s, r.lat_deg, r.lon_deg});
  return track;
}

std::string TracksToGeoJson(const std::vector<Track>& tracks) {
  // The key order of a sorted JSON object, no spaces, as nlohmann::json::dump() writes it.
  std::string s = "{\"features\":[";
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    const auto segs = Segments(t);
    s += i ? ",{" : "{";
    s += segs.size() == 1 ? "\"geometry\":{\"coordinates\":" : "\"geometry\":{\"coordinates\":[";
    size_t n = 0;
    for (size_t k = 0; k < segs.size(); ++k) {
      s += k ? ",[" : "[";
      for (size_t j = 0; j < segs[k].size(); ++j) {
        const TrackPoint& p = segs[k][j];
        s += j ? ",[" : "[";
        AppendJsonFixed(&s, p.lon_deg, 8);  // [lon, lat(, alt)]
        s += ',';
        AppendJsonFixed(&s, p.lat_deg, 8);
        if (std::isfinite(p.alt_m)) {
          s += ',';
          AppendJsonFixed(&s, p.alt_m, 3);
        }
        s += ']';
      }
      s += ']';
      n += segs[k].size();
    }
    s += segs.size() == 1 ? ",\"type\":\"LineString\"}" : "],\"type\":\"MultiLineString\"}";
    s += ",\"properties\":{\"name\":" + nlohmann::json(t.name).dump() +
         ",\"points\":" + std::to_string(n);
    if (n > 0) {
      s += ",\"time_end\":\"" + IsoUtcTime(segs.back().back().time_s) + "\"";
      s += ",\"time_start\":\"" + IsoUtcTime(segs.front().front().time_s) + "\"";
    }
    s += "},\"type\":\"Feature\"}";
  }
  s += "],\"type\":\"FeatureCollection\"}\n";
  return s;
}

std::string TracksToKml(const std::vector<Track>& tracks, const std::string& document_name) {
  // KML colours are aabbggrr.
  static const char* kColors[] = {"ff1f77b4", "ff0e7fff", "ff2ca02c", "ff2827d6", "ffbd6794"};
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  s += "<name>" + EscapeXml(document_name) + "</name>\n";
  for (size_t i = 0; i < tracks.size(); ++i) {
    s += "<Style id=\"track" + std::to_string(i) + "\"><LineStyle><color>" + kColors[i % 5] +
         "</color><width>3</width></LineStyle></Style>\n";
  }
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    const auto segs = Segments(t);
    s += "<Placemark>\n<name>" + EscapeXml(t.name) + "</name>\n";
    s += "<styleUrl>#track" + std::to_string(i) + "</styleUrl>\n";
    if (segs.size() != 1) s += "<MultiGeometry>\n";
    for (const auto& seg : segs) {
      s += "<LineString>\n<tessellate>1</tessellate>\n<coordinates>\n";
      for (const TrackPoint& p : seg) {
        AddFixed(&s, p.lon_deg, 8);
        s += ',';
        AddFixed(&s, p.lat_deg, 8);
        if (std::isfinite(p.alt_m)) {
          s += ',';
          AddFixed(&s, p.alt_m, 3);
        }
        s += '\n';
      }
      s += "</coordinates>\n</LineString>\n";
    }
    if (segs.size() != 1) s += "</MultiGeometry>\n";
    s += "</Placemark>\n";
  }
  s += "</Document>\n</kml>\n";
  return s;
}

std::string TracksToGpx(const std::vector<Track>& tracks, const std::string& creator) {
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<gpx version=\"1.1\" creator=\"" + EscapeXml(creator) +
       "\" xmlns=\"http://www.topografix.com/GPX/1/1\" "
       "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:schemaLocation=\"http://www.topografix.com/GPX/1/1 "
       "http://www.topografix.com/GPX/1/1/gpx.xsd\">\n";
  for (const Track& t : tracks) {
    s += "  <trk>\n    <name>" + EscapeXml(t.name) + "</name>\n";
    for (const auto& seg : Segments(t)) {
      s += "    <trkseg>\n";
      for (const TrackPoint& p : seg) {
        s += "      <trkpt lat=\"";
        AddFixed(&s, p.lat_deg, 8);
        s += "\" lon=\"";
        AddFixed(&s, WrapLon(p.lon_deg), 8);
        s += "\">";
        if (std::isfinite(p.alt_m)) {
          s += "<ele>";
          AddFixed(&s, p.alt_m, 3);
          s += "</ele>";
        }
        if (std::isfinite(p.time_s)) {
          s += "<time>";
          AppendIsoUtcTime(&s, p.time_s);
          s += "</time>";
        }
        s += "</trkpt>\n";
      }
      s += "    </trkseg>\n";
    }
    s += "  </trk>\n";
  }
  s += "</gpx>\n";
  return s;
}

std::string TracksToCsv(const std::vector<Track>& tracks) {
  std::string s = "track,time_s,lat_deg,lon_deg,alt_m\n";
  for (const Track& t : tracks) {
    std::string name = t.name;
    if (name.find_first_of(",\"") != std::string::npos) {
      std::string q = "\"";
      for (char ch : name) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      name = q + "\"";
    }
    for (const TrackPoint& p : t.points) {
      if (IsGap(p)) continue;
      s += name;
      s += ',';
      AddFixed(&s, p.time_s, 3);
      s += ',';
      AddFixed(&s, p.lat_deg, 8);
      s += ',';
      AddFixed(&s, p.lon_deg, 8);
      s += ',';
      if (std::isfinite(p.alt_m)) AddFixed(&s, p.alt_m, 3);
      s += '\n';
    }
  }
  return s;
}

Status WriteTrackExports(const std::vector<Track>& tracks, const std::string& out_dir,
                         std::vector<std::string>* written) {
  const std::pair<std::string, std::string> files[] = {
      {"tracks.geojson", TracksToGeoJson(tracks)},
      {"tracks.kml", TracksToKml(tracks, "navfuse tracks")},
      {"tracks.gpx", TracksToGpx(tracks, "navfuse")},
      {"tracks.csv", TracksToCsv(tracks)}};
  for (const auto& [name, content] : files) {
    const std::string path = out_dir + "/" + name;
    Status st = WriteTextFile(path, content);
    if (!st) return st;
    if (written) written->push_back(path);
  }
  return Status::Ok();
}

}  // namespace navfuse
