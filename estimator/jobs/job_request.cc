// What a request is made from besides the options: a calibration file, the outage spec.
#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/exports.h"

namespace navfuse {

Status ReadCalibrationFile(const std::string& path, CalibrationFile* out) {
  std::ifstream f(path);
  if (!f) return Status::Error(path + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  nlohmann::json j;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    Status st = YamlToJson(text, &j);
    if (!st.ok()) return Status::Error(path + ": " + st.message());
  } else {
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      return Status::Error(path + ": not JSON: " + e.what());
    }
  }
  out->path = path;
  out->calibration = Calibration();
  out->sigma = ZeroSigma();
  out->sigma.hard_iron_gauss.setZero();
  const std::string err = CalibrationFromJson(j, &out->calibration, &out->sigma);
  if (!err.empty()) return Status::Error(path + ": " + err);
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
