// What a request is made from besides the options: a calibration file, the outage spec.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/exports.h"

namespace navfuse {

namespace {

constexpr const char* kAccepted =
    "; --calibration takes calibration.json, calibration.yaml or summary.json from navfuse "
    "calibrate, or its VN-100 script vn100_mag_compensation.txt";

// Control bytes other than tab and line ends in the first 4 KB: an image, an archive, a bag.
bool LooksBinary(const std::string& text) {
  const size_t n = std::min<size_t>(text.size(), 4096);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return true;
  }
  return false;
}

// "line L, column C" of a byte offset (1-based, as nlohmann's parse_error counts it).
std::string LineColumn(const std::string& text, size_t byte) {
  const size_t at = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const size_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
  const size_t previous_end = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const size_t column = previous_end == std::string::npos ? at + 1 : at - previous_end;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// The first line that is neither blank nor a comment (#, %, //) starts with '$': a VN-100 script.
bool IsVn100Script(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line[first] == '%' ||
        line.compare(first, 2, "//") == 0)
      continue;
    return line[first] == '$';
  }
  return false;
}

// The calibration file's content as JSON (JSON, YAML); "" or what is wrong, without the path.
std::string ParseCalibrationText(const std::string& text, bool yaml, nlohmann::json* j) {
  if (yaml) {
    Status st = YamlToJson(text, j);
    return st.ok() ? "" : st.message();
  }
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return std::string("empty file") + kAccepted;
  if (text[first] != '{') return std::string("not a calibration file") + kAccepted;
  try {
    *j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return "not valid JSON at " + LineColumn(text, e.byte);
  } catch (const nlohmann::json::exception&) {
    return "not valid JSON";
  }
  return "";
}

}  // namespace

Status ReadCalibrationFile(const std::string& path, CalibrationFile* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Error(path + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  if (LooksBinary(text))
    return Status::Error(path + ": not a calibration file (binary data)" + kAccepted);
  out->path = path;
  out->calibration = Calibration();
  out->sigma = ZeroSigma();
  out->sigma.hard_iron_gauss.setZero();
  const std::string ext = std::filesystem::path(path).extension().string();
  const bool yaml = ext == ".yaml" || ext == ".yml";
  if (!yaml && IsVn100Script(text)) {
    // The VN-100 register-23 script: C and B of register 23 are S and b; no sigma.
    bool has_write_settings = false;
    Status st = ParseVn100CommandScript(text, &out->calibration.soft_iron,
                                        &out->calibration.hard_iron_gauss, &has_write_settings);
    if (!st.ok()) return Status::Error(path + ": " + st.message());
  } else {
    nlohmann::json j;
    std::string err = ParseCalibrationText(text, yaml, &j);
    if (err.empty()) err = CalibrationFromJson(j, &out->calibration, &out->sigma);
    if (!err.empty()) return Status::Error(path + ": " + err);
  }
  if (!out->calibration.hard_iron_gauss.allFinite() || !out->calibration.soft_iron.allFinite() ||
      std::abs(out->calibration.soft_iron.determinant()) < 1e-9)
    return Status::Error(path + ": the calibration is not usable (NaN or singular soft iron)");
  return Status::Ok();
}

bool ParseOutageSpec(const std::string& text, OutageOptions* o, bool* enabled) {
  if (text == "off" || text == "0" || text == "none") {
    *enabled = false;
    return true;
  }
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    size_t used = 0;
    const double len = std::stod(text.substr(0, colon), &used);
    if (used != colon) return false;
    const std::string rest = text.substr(colon + 1);
    const double period = std::stod(rest, &used);
    if (used != rest.size()) return false;
    if (!(len > 0 && period > len)) return false;
    o->length_s = len;
    o->period_s = period;
  } catch (...) {
    return false;
  }
  *enabled = true;
  return true;
}

}  // namespace navfuse
