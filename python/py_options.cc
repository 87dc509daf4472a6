#include "python/py_options.h"

#include <filesystem>
#include <functional>

#include "estimator/jobs/job_steps.h"
#include "estimator/outputs/option_fields.h"

namespace navfuse::python {
namespace {

// One group of options: its summary.json name, its defaults (for the names), and its setter.
struct Group {
  std::string name;  // "" for the command's own flat options (calibrate, filter)
  std::function<nlohmann::json()> fields;
  std::function<std::string(const nlohmann::json&)> apply;
};

template <class O, class Visit>
Group MakeGroup(const std::string& name, O* o, Visit visit) {
  return {name, [o, visit] { return OptionsToJson(*o, visit); },
          [o, visit](const nlohmann::json& j) { return OptionsFromJson(j, o, visit); }};
}

Group OutputsGroup(JobRequest* r) {
  return {"outputs", [r] { return OutputOptionsJson(*r); },
          [r](const nlohmann::json& j) -> std::string {
            for (const auto& [k, v] : j.items()) {
              if (k != "baseline_csv_interval_s") return "unknown option '" + k + "'";
              if (!v.is_number() || v.get<double>() < 0)
                return k + ": expected a number of seconds >= 0";
              r->baseline_csv_interval_s = v.get<double>();
            }
            return "";
          }};
}

// The circles fit's options with the verdict's thresholds as "verdict", as summary.json prints
// them (options.calibration; calibrate: options).
Group CalibrationGroup(const std::string& name, JobRequest* r) {
  const Group fit = MakeGroup(name, &r->calibration_options, CalibrationOptionFields());
  const Group verdict = MakeGroup("verdict", &r->verdict_options, VerdictOptionFields());
  return {name,
          [r] { return CalibrationOptionsToJson(r->calibration_options, r->verdict_options); },
          [fit, verdict](const nlohmann::json& j) -> std::string {
            nlohmann::json rest = j;
            if (!j.contains("verdict")) return fit.apply(rest);
            rest.erase("verdict");
            const std::string err = verdict.apply(j["verdict"]);
            if (!err.empty()) return "verdict: " + err;
            return rest.empty() ? "" : fit.apply(rest);
          }};
}

std::vector<Group> Groups(const std::string& command, JobRequest* r) {
  const Group calibration = CalibrationGroup("calibration_options", r);
  if (command == "calibrate") return {CalibrationGroup("", r)};
  if (command == "filter")
    return {MakeGroup("", &r->filter_options, FilterOptionFields()), calibration, OutputsGroup(r)};
  return {MakeGroup("smoother", &r->smoother_options, SmootherOptionFields()),
          MakeGroup("filter", &r->filter_options, FilterOptionFields()), calibration,
          OutputsGroup(r)};
}

// Sorts the keyword arguments into the groups; TypeError for a name no group has.
std::vector<nlohmann::json> SortOptions(const std::string& command,
                                        const std::vector<Group>& groups,
                                        const py::kwargs& options) {
  std::vector<nlohmann::json> given(groups.size(), nlohmann::json::object());
  for (const auto& [key, value] : options) {
    const std::string k = py::str(key);
    bool placed = false;
    for (size_t g = 0; g < groups.size() && !placed; ++g) {
      if (groups[g].name.empty() || groups[g].name != k) continue;
      if (!py::isinstance<py::dict>(value))
        throw py::type_error(command + "(): " + k + " must be a dict of options");
      given[g].update(PythonToJson(value));
      placed = true;
    }
    std::vector<size_t> owners;
    for (size_t g = 0; g < groups.size() && !placed; ++g)
      if (groups[g].fields().contains(k)) owners.push_back(g);
    for (size_t g : owners)  // the command's own options before a group's
      if (groups[g].name.empty()) owners = {g};
    if (owners.size() > 1)
      throw py::type_error(command + "(): '" + k + "' is an option of both " +
                           groups[owners[0]].name + " and " + groups[owners[1]].name +
                           ": pass it as " + groups[owners[0]].name + "={'" + k + "': ...}");
    if (owners.size() == 1) {
      given[owners[0]][k] = PythonToJson(value);
      placed = true;
    }
    if (!placed)
      throw py::type_error(command + "() got an unexpected keyword argument '" + k +
                           "' (not an option of summary.json's \"options\")");
  }
  return given;
}

std::optional<CalibrationFile> Prior(const py::object& c) {
  if (c.is_none()) return std::nullopt;
  CalibrationFile file;
  if (py::isinstance<py::str>(c) || py::hasattr(c, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(c));
    const Status st = ReadCalibrationFile(path, &file);
    if (!st.ok()) Raise(st, !std::filesystem::exists(path));
    return file;
  }
  const bool result = py::hasattr(c, "summary");
  const nlohmann::json j = PythonToJson(result ? c.attr("summary") : c);
  file.path =
      result ? "navfuse." + j.value("command", std::string("job")) + " result" : "calibration dict";
  file.sigma = ZeroSigma();
  file.sigma.hard_iron_gauss.setZero();
  const std::string err = CalibrationFromJson(j, &file.calibration, &file.sigma);
  if (!err.empty()) throw py::value_error("calibration: " + err);
  return file;
}

}  // namespace

JobRequest MakeRequest(const std::string& command, const py::object& calibration,
                       const py::object& outage, const py::kwargs& options) {
  JobRequest r;
  r.command = command;
  if (command == "filter") r.baseline_csv_interval_s = 0;
  const std::vector<Group> groups = Groups(command, &r);
  const std::vector<nlohmann::json> given = SortOptions(command, groups, options);
  for (size_t g = 0; g < groups.size(); ++g) {
    if (given[g].empty()) continue;
    const std::string err = groups[g].apply(given[g]);
    const std::string where = groups[g].name.empty() ? "" : groups[g].name + ": ";
    if (!err.empty()) throw py::type_error(command + "(): " + where + err);
  }
  r.calibration = Prior(calibration);
  if (outage.is_none() || (py::isinstance<py::bool_>(outage) && !outage.cast<bool>())) {
    r.outage_enabled = false;
    r.outage_text = "off";
  } else {
    r.outage_text = py::str(outage);
    if (!ParseOutageSpec(r.outage_text, &r.outage, &r.outage_enabled))
      throw py::value_error("outage: expected LEN:PERIOD in seconds with LEN < PERIOD, or off");
  }
  return r;
}

nlohmann::json RequestToJson(const JobRequest& r) {
  nlohmann::json j = {
      {"command", r.command},
      {"inputs", r.inputs},
      {"command_line", r.command_line},
      {"calibration_options", OptionsToJson(r.calibration_options, CalibrationOptionFields())},
      {"verdict_options", OptionsToJson(r.verdict_options, VerdictOptionFields())},
      {"filter_options", OptionsToJson(r.filter_options, FilterOptionFields())},
      {"smoother_options", OptionsToJson(r.smoother_options, SmootherOptionFields())},
      {"outage_enabled", r.outage_enabled},
      {"outage", {r.outage.length_s, r.outage.period_s, r.outage.margin_s}},
      {"outage_text", r.outage_text},
      {"baseline_csv_interval_s", r.baseline_csv_interval_s}};
  if (r.calibration)
    j["prior"] = {
        {"path", r.calibration->path},
        {"calibration", CalibrationToJson(r.calibration->calibration, &r.calibration->sigma)}};
  return j;
}

JobRequest RequestFromJson(const nlohmann::json& j) {
  JobRequest r;
  r.command = j["command"];
  r.inputs = j["inputs"].get<std::vector<std::string>>();
  r.command_line = j["command_line"];
  OptionsFromJson(j["calibration_options"], &r.calibration_options, CalibrationOptionFields());
  OptionsFromJson(j.value("verdict_options", nlohmann::json::object()), &r.verdict_options,
                  VerdictOptionFields());
  OptionsFromJson(j["filter_options"], &r.filter_options, FilterOptionFields());
  OptionsFromJson(j["smoother_options"], &r.smoother_options, SmootherOptionFields());
  r.outage_enabled = j["outage_enabled"];
  r.outage = {j["outage"][0], j["outage"][1], j["outage"][2]};
  r.outage_text = j["outage_text"];
  r.baseline_csv_interval_s = j["baseline_csv_interval_s"];
  if (j.contains("prior")) {
    CalibrationFile f;
    f.path = j["prior"]["path"];
    f.sigma = ZeroSigma();
    CalibrationFromJson(j["prior"]["calibration"], &f.calibration, &f.sigma);
    r.calibration = f;
  }
  return r;
}

}  // namespace navfuse::python
