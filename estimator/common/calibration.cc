#include "estimator/common/calibration.h"

namespace navfuse {
namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Mat(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

nlohmann::json Flat(const Calibration& c) {
  return {{"hard_iron_gauss", Vec(c.hard_iron_gauss)},
          {"soft_iron", Mat(c.soft_iron)},
          {"heading_offset_deg", c.heading_offset_deg},
          {"gyro_bias_rad_s", c.gyro_bias_rad_s},
          {"accel_bias_m_s2", c.accel_bias_m_s2},
          {"velocity_scale", c.velocity_scale},
          {"x_c_m", c.x_c_m},
          {"gps_time_offset_s", c.gps_time_offset_s},
          {"gps_antenna_x_m", c.gps_antenna_x_m}};
}

std::string ReadFlat(const nlohmann::json& j, Calibration* c) {
  try {
    if (j.contains("hard_iron_gauss")) {
      const auto& v = j.at("hard_iron_gauss");
      if (!v.is_array() || v.size() != 3) return "hard_iron_gauss must be 3 numbers";
      for (int i = 0; i < 3; ++i) c->hard_iron_gauss[i] = v[i].get<double>();
    }
    if (j.contains("soft_iron")) {
      const auto& m = j.at("soft_iron");
      if (!m.is_array() || m.size() != 3) return "soft_iron must be 3 rows of 3 numbers";
      for (int r = 0; r < 3; ++r) {
        if (!m[r].is_array() || m[r].size() != 3) return "soft_iron must be 3 rows of 3 numbers";
        for (int k = 0; k < 3; ++k) c->soft_iron(r, k) = m[r][k].get<double>();
      }
    }
    auto num = [&](const char* key, double* out) {
      if (j.contains(key) && j.at(key).is_number()) *out = j.at(key).get<double>();
    };
    num("heading_offset_deg", &c->heading_offset_deg);
    num("gyro_bias_rad_s", &c->gyro_bias_rad_s);
    num("accel_bias_m_s2", &c->accel_bias_m_s2);
    num("velocity_scale", &c->velocity_scale);
    num("x_c_m", &c->x_c_m);
    num("gps_time_offset_s", &c->gps_time_offset_s);
    num("gps_antenna_x_m", &c->gps_antenna_x_m);
  } catch (const nlohmann::json::exception& e) {
    return e.what();
  }
  return {};
}

}  // namespace

nlohmann::json CalibrationToJson(const Calibration& c, const Calibration* sigma) {
  nlohmann::json j = Flat(c);
  if (sigma) j["sigma"] = Flat(*sigma);
  return j;
}

std::string CalibrationFromJson(const nlohmann::json& j, Calibration* c, Calibration* sigma) {
  if (!j.is_object()) return "calibration must be a JSON object";
  // Accept a whole summary.json / TRUTH.json as well as the calibration object itself.
  const nlohmann::json& cal = j.contains("calibration") ? j.at("calibration") : j;
  std::string err = ReadFlat(cal, c);
  if (err.empty() && sigma && cal.contains("sigma")) err = ReadFlat(cal.at("sigma"), sigma);
  return err;
}

}  // namespace navfuse
