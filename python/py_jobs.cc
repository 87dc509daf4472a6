// calibrate, filter, smooth, compare: the jobs of estimator/jobs/pipeline.h computed with the GIL
// released, kept in memory as a Result (summary, trajectories), written by Result.write.
#include <cmath>
#include <mutex>

#include "python/py_options.h"

namespace navfuse::python {
namespace {

struct PyResult {
  std::shared_ptr<const Drive> drive;  // as read, for a re-run after unpickling
  JobRequest request;                  // without progress
  std::shared_ptr<const JobRun> run;   // null after unpickling: write() computes it again
  nlohmann::json summary;
  std::vector<std::pair<std::string, Columns>> trajectories;
};

// The progress callback, called from the solver's threads: the GIL taken for each call, the
// first exception kept and raised when the job returns.
struct Progress {
  py::object callback;
  std::mutex mutex;
  std::optional<py::error_already_set> error;

  void operator()(const SmootherProgress& p) {
    py::gil_scoped_acquire gil;
    if (error) return;
    try {
      callback(p.stage, p.iteration, p.cost);
    } catch (py::error_already_set& e) {
      error = std::move(e);
    }
  }
};

std::string Quoted(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "'" : ", '") + x + "'";
  return s;
}

Status Compute(const PyResult& r, std::unique_ptr<JobRun>* run) {
  py::gil_scoped_release release;
  return ComputeJob(*r.drive, r.request, run);
}

PyResult RunJob(const std::string& command, const py::object& drive_or_paths,
                const py::object& calibration, const py::object& outage, const py::object& progress,
                const py::kwargs& options) {
  PyResult r;
  r.request = MakeRequest(command, calibration, outage, options);
  r.drive = DriveArgument(drive_or_paths);
  r.request.inputs = DriveInputs(*r.drive);
  r.request.command_line =
      "navfuse." + command + "(navfuse.read(" + Quoted(r.request.inputs) + "))";
  std::shared_ptr<Progress> p;
  if (!progress.is_none()) {
    p = std::make_shared<Progress>();
    p->callback = progress;
    r.request.progress = [p](const SmootherProgress& x) { (*p)(x); };
  }
  std::unique_ptr<JobRun> run;
  const Status st = Compute(r, &run);
  r.request.progress = nullptr;
  if (p && p->error) throw std::move(*p->error);
  if (!st.ok()) {
    const std::string what = r.request.inputs.empty() ? "" : r.request.inputs.front() + ": ";
    Raise(Status::Error(what + st.message()), false);
  }
  r.summary = run->SummaryJson(r.request);
  for (auto& [name, t] : run->Trajectories(r.request))
    r.trajectories.emplace_back(name, TrajectoryColumns(t));
  r.run = std::move(run);
  return r;
}

py::list Write(PyResult& r, const py::object& outdir) {
  JobRequest request = r.request;
  request.out_dir = py::str(py::module_::import("os").attr("fspath")(outdir));
  if (!r.run) {
    std::unique_ptr<JobRun> run;
    const Status st = Compute(r, &run);
    if (!st.ok()) Raise(st, false);
    r.run = std::move(run);
  }
  JobOutput out;
  Status st;
  {
    py::gil_scoped_release release;
    st = r.run->Write(request, &out);
  }
  if (!st.ok()) Raise(st, st.message().rfind(request.out_dir, 0) == 0);
  py::list files;
  for (const auto& f : out.files) files.append(f);
  return files;
}

py::object MainTrajectory(const PyResult& r) {
  for (const auto& [name, c] : r.trajectories)
    if (name == "trajectory.csv") return py::cast(c);
  return py::none();
}

py::tuple State(const PyResult& r) {
  py::list t;
  for (const auto& [name, c] : r.trajectories) t.append(py::make_tuple(name, c));
  return py::make_tuple(1, RequestToJson(r.request).dump(), r.summary.dump(), t,
                        PyDrive{r.drive, nullptr});
}

PyResult FromState(const py::tuple& s) {
  if (s.size() != 5 || s[0].cast<int>() != 1)
    throw std::runtime_error("navfuse.Result: not a pickle of this version of navfuse");
  PyResult r;
  r.request = RequestFromJson(nlohmann::json::parse(s[1].cast<std::string>()));
  r.summary = nlohmann::json::parse(s[2].cast<std::string>());
  for (const auto& t : s[3].cast<py::list>())
    r.trajectories.emplace_back(t.cast<py::tuple>()[0].cast<std::string>(),
                                t.cast<py::tuple>()[1].cast<Columns>());
  r.drive = s[4].cast<PyDrive>().drive;
  return r;
}

const char* kOptionsDoc =
    "Options are keyword arguments with the names summary.json \"options\" prints. calibrate "
    "takes the circle-finding options flat (min_turns=..., bootstrap_samples=...); filter its "
    "own flat (crossover_hz=...); smooth and compare take them in the groups of summary.json: "
    "smoother={...}, filter={...}, calibration_options={...} (summary.json's "
    "\"calibration\"), outputs={'baseline_csv_interval_s': ...}, or flat where the name belongs "
    "to one group only (knot_interval_s=0.5). The calibration verdict's thresholds are "
    "verdict={'good_turns': ...} (summary.json's options.verdict, in smooth and compare "
    "options.calibration.verdict). An unknown name raises TypeError naming it.\n"
    "calibration: the --calibration of the command: a calibration.json/.yaml or summary.json "
    "path, a Result, or a dict like summary.json's \"calibration\" (with \"sigma\"); None: the "
    "circles found in the drive.\n"
    "progress: called as progress(stage, iteration, cost) while the smoother solves (the GIL is "
    "released during the solve).\n"
    "Raises ValueError with the command's message when the data cannot give the result, "
    "OSError when a file cannot be read.";

void DefJob(py::module_& m, const char* name, const std::string& doc, bool smoother) {
  const std::string command = name;
  const std::string full = doc + "\n\n" + kOptionsDoc;
  if (command == "calibrate") {
    m.def(
        name,
        [command](const py::object& d, const py::kwargs& kw) {
          return RunJob(command, d, py::none(), py::none(), py::none(), kw);
        },
        py::arg("drive"), full.c_str());
  } else if (smoother) {
    m.def(
        name,
        [command](const py::object& d, const py::object& calibration, const py::object& outage,
                  const py::object& progress, const py::kwargs& kw) {
          return RunJob(command, d, calibration, outage, progress, kw);
        },
        py::arg("drive"), py::arg("calibration") = py::none(), py::arg("outage") = "60:180",
        py::arg("progress") = py::none(), full.c_str());
  } else {
    m.def(
        name,
        [command](const py::object& d, const py::object& calibration, const py::object& progress,
                  const py::kwargs& kw) {
          return RunJob(command, d, calibration, py::none(), progress, kw);
        },
        py::arg("drive"), py::arg("calibration") = py::none(), py::arg("progress") = py::none(),
        full.c_str());
  }
}

}  // namespace

Columns TrajectoryColumns(const Trajectory& t) {
  static const char* kColumns[] = {"time_s",  "lat_deg",     "lon_deg",  "east_m",
                                   "north_m", "heading_deg", "speed_m_s"};
  const size_t n = t.rows.size();
  std::vector<std::vector<double>> cols(7 + t.extra_columns.size(), std::vector<double>(n));
  for (size_t i = 0; i < n; ++i) {
    const TrajectoryRow& r = t.rows[i];
    double h = std::fmod(r.heading_deg, 360.0);  // as trajectory.csv prints it
    if (h < 0) h += 360.0;
    const double base[7] = {r.time_s, r.lat_deg, r.lon_deg, r.east_m, r.north_m, h, r.speed_m_s};
    for (size_t k = 0; k < 7; ++k) cols[k][i] = base[k];
    for (size_t k = 0; k < r.extra.size() && k < t.extra_columns.size(); ++k)
      cols[7 + k][i] = r.extra[k];
  }
  Columns c;
  c.rows = n;
  for (size_t k = 0; k < cols.size(); ++k)
    c.arrays[py::str(k < 7 ? std::string(kColumns[k]) : t.extra_columns[k - 7])] = Column(cols[k]);
  return c;
}

void BindJobs(py::module_& m) {
  py::class_<PyResult>(
      m, "Result",
      "What calibrate, filter, smooth or compare computed, in memory: summary (the whole "
      "summary.json as a dict), calibration and sigma, metrics, flags, notes, options, the "
      "trajectory (trajectory.csv's columns as numpy arrays) and write(outdir), which writes "
      "exactly the files the command writes. Picklable (write() after unpickling computes the "
      "job again from the pickled drive and options).")
      .def_property_readonly(
          "command", [](const PyResult& r) { return r.request.command; },
          "'calibrate', 'filter', 'smooth' or 'compare'.")
      .def_property_readonly(
          "summary", [](const PyResult& r) { return JsonToPython(r.summary); },
          "summary.json as a dict (solver.steps: the steps run so far).")
      .def_property_readonly(
          "calibration",
          [](const PyResult& r) {
            nlohmann::json c = r.summary["calibration"];
            c.erase("sigma");
            return JsonToPython(c);
          },
          "The estimate under summary.json's \"calibration\" keys (hard_iron_gauss, soft_iron, "
          "heading_offset_deg, ...), without sigma.")
      .def_property_readonly(
          "sigma",
          [](const PyResult& r) {
            return JsonToPython(r.summary["calibration"].value("sigma", nlohmann::json::object()));
          },
          "1-sigma of each calibration value, same keys.")
      .def_property_readonly(
          "metrics", [](const PyResult& r) { return JsonToPython(r.summary["metrics"]); },
          "summary.json \"metrics\".")
      .def_property_readonly(
          "flags", [](const PyResult& r) { return JsonToPython(r.summary["flags"]); },
          "summary.json \"flags\": what data screening found.")
      .def_property_readonly(
          "notes", [](const PyResult& r) { return JsonToPython(r.summary["notes"]); },
          "summary.json \"notes\".")
      .def_property_readonly(
          "options", [](const PyResult& r) { return JsonToPython(r.summary["options"]); },
          "summary.json \"options\": every option the job ran with.")
      .def_property_readonly("trajectory", &MainTrajectory,
                             "trajectory.csv's columns (Columns of numpy arrays: time_s, "
                             "lat_deg, lon_deg, east_m, north_m, heading_deg, speed_m_s and the "
                             "extra columns); None for calibrate.")
      .def_property_readonly(
          "trajectories",
          [](const PyResult& r) {
            py::dict d;
            for (const auto& [name, c] : r.trajectories) d[py::str(name)] = c;
            return d;
          },
          "Every trajectory.csv the job writes, by path relative to the output folder "
          "('trajectory.csv', 'outage/trajectory.csv', 'baseline/trajectory.csv').")
      .def("write", &Write, py::arg("outdir"),
           "write(outdir) -> list of str\n\nWrites exactly the files the command writes with -o "
           "outdir (created if missing); returns their paths relative to outdir. OSError when a "
           "file cannot be written.")
      .def("__repr__",
           [](const PyResult& r) {
             return "<navfuse.Result of " + r.request.command + " on " + Quoted(r.request.inputs) +
                    ">";
           })
      .def(py::pickle(&State, &FromState));

  DefJob(m, "calibrate",
         "calibrate(drive, **options) -> Result\n\nMagnetometer hard/soft iron from a circles "
         "run, as `navfuse calibrate`. drive: a Drive, a path or a list of paths.",
         false);
  DefJob(m, "filter",
         "filter(drive, calibration=None, progress=None, **options) -> Result\n\nThe "
         "complementary-filter baseline, as `navfuse filter`.",
         false);
  DefJob(m, "smooth",
         "smooth(drive, calibration=None, outage='60:180', progress=None, **options) -> "
         "Result\n\nThe factor-graph smoother with the baseline beside it and the GPS-outage "
         "re-solve (outage 'LEN:PERIOD' in s, or None/'off'), as `navfuse smooth`.",
         true);
  DefJob(m, "compare",
         "compare(drive, calibration=None, outage='60:180', progress=None, **options) -> "
         "Result\n\nAs smooth, with metrics['comparison'] the side-by-side table, as `navfuse "
         "compare`.",
         true);
}

}  // namespace navfuse::python
