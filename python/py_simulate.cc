// navfuse.simulate: a drive with known truth, as `navfuse simulate` makes it.
#include "estimator/simulation/simulator.h"
#include "estimator/simulation/simulator_fields.h"
#include "python/py_common.h"

namespace navfuse::python {
namespace {

// The keyword arguments by TRUTH.json's names ("options" and "noise"); TypeError naming an
// unknown one or a wrong value.
void SetOptions(const py::kwargs& kw, SimulatorOptions* o) {
  nlohmann::json options = nlohmann::json::object(), noise = nlohmann::json::object();
  const nlohmann::json known_noise = OptionsToJson(*o, SimulatorNoiseFields());
  for (const auto& [key, value] : kw) {
    const std::string k = py::str(key);
    const nlohmann::json v = PythonToJson(value);
    if (k == "hard_iron_gauss" || k == "soft_iron") {
      const std::vector<double> x = py::module_::import("numpy")
                                        .attr("asarray")(value, "float64")
                                        .attr("ravel")()
                                        .attr("tolist")()
                                        .cast<std::vector<double>>();
      const size_t n = k == "soft_iron" ? 9 : 3;
      if (x.size() != n)
        throw py::type_error("simulate(): " + k + ": expected " + std::to_string(n) + " numbers");
      for (size_t i = 0; i < n; ++i)
        (k == "soft_iron" ? o->soft_iron(i / 3, i % 3) : o->hard_iron_gauss[i]) = x[i];
    } else {
      (known_noise.contains(k) ? noise : options)[k] = v;
    }
  }
  for (const std::string& err : {OptionsFromJson(options, o, SimulatorOptionFields()),
                                 OptionsFromJson(noise, o, SimulatorNoiseFields())})
    if (!err.empty()) throw py::type_error("simulate(): " + err);
}

py::tuple SimulatePy(uint64_t seed, double duration_s, bool noise_free, bool planar,
                     const py::kwargs& kw) {
  SimulatorOptions o;
  o.seed = seed;
  o.duration_s = duration_s;
  SetOptions(kw, &o);
  if (noise_free) o = NoiseFreeOptions(o);
  if (planar) o = PlanarOptions(o);
  const std::string err = CheckSimulatorOptions(o);
  if (!err.empty()) throw py::value_error("simulate: " + err);
  std::shared_ptr<SimulatedDrive> sim;
  {
    py::gil_scoped_release release;
    sim = std::make_shared<SimulatedDrive>(Simulate(o));
  }
  auto drive = std::make_shared<Drive>(sim->drive);
  py::dict truth = JsonToPython(TruthToJson(*sim, "truth_trajectory.csv"));
  truth["trajectory"] = TrajectoryColumns(TruthTrajectory(*sim));
  return py::make_tuple(PyDrive{drive, nullptr}, truth);
}

}  // namespace

void BindSimulate(py::module_& m) {
  m.def("simulate", &SimulatePy, py::arg("seed") = 1, py::arg("duration_s") = 600.0,
        py::arg("noise_free") = false, py::arg("planar") = false,
        "simulate(seed=1, duration_s=600.0, noise_free=False, planar=False, **options) -> "
        "(Drive, dict)\n\n"
        "A drive with known truth, as `navfuse simulate` makes it (circles, then a city loop; "
        "VN-100 at 40 Hz, GPS at 1 Hz); the Drive holds the samples as simulated (the drive log "
        "rounds them as the sentences print). The dict is TRUTH.json (calibration, noise, "
        "options, ...) with 'trajectory': the truth trajectory as Columns.\n"
        "options: any name of TRUTH.json's \"options\" or \"noise\" (laps=2, x_c_m=1.0, "
        "hard_iron_gauss=[...], soft_iron=3x3, gps_dropout_s=0, ...); an unknown one raises "
        "TypeError. noise_free: every random part zeroed (--noise-free); planar: the planar "
        "model holds exactly (--planar). Same seed and options, same drive.");
}

}  // namespace navfuse::python
