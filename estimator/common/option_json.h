// Options structs to JSON and back by name, through a visitor that calls f(name, field) for
// every field (estimator/outputs/option_fields.h, estimator/simulation/simulator_fields.h).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

namespace navfuse {

// The fields as a JSON object; a double that is not finite is null.
template <class O, class Visit>
nlohmann::json OptionsToJson(const O& o, Visit visit) {
  nlohmann::json j = nlohmann::json::object();
  visit(o, [&j](const char* name, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_floating_point_v<T>) {
      j[name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
    } else {
      j[name] = v;
    }
  });
  return j;
}

// Sets the fields j names (null: NaN for a double). Returns an error text naming the first key
// that is not a field or has the wrong type, empty on success.
template <class O, class Visit>
std::string OptionsFromJson(const nlohmann::json& j, O* o, Visit visit) {
  if (!j.is_object()) return "options: expected an object";
  std::string err;
  size_t used = 0;
  visit(*o, [&](const char* name, auto& v) {
    using T = std::decay_t<decltype(v)>;
    const auto it = j.find(name);
    if (it == j.end() || !err.empty()) return;
    ++used;
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean())
        err = std::string(name) + ": expected true or false";
      else
        v = it->template get<bool>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (it->is_null())
        v = std::nan("");
      else if (!it->is_number())
        err = std::string(name) + ": expected a number";
      else
        v = it->template get<T>();
    } else {
      if (!it->is_number_integer())
        err = std::string(name) + ": expected an integer";
      else
        v = it->template get<T>();
    }
  });
  if (!err.empty() || used == j.size()) return err;
  const nlohmann::json known = OptionsToJson(*o, visit);
  for (const auto& [key, value] : j.items())
    if (!known.contains(key)) return "unknown option '" + key + "'";
  return err;
}

}  // namespace navfuse
