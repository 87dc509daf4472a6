// What the files of the Python module share: JSON to and from Python objects, the column
// tables (Columns), the Drive wrapper, and the Bind* function of each file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/common/trajectory.h"

namespace navfuse::python {

namespace py = pybind11;

// Through Python's json module: NaN arrives as None, as in summary.json.
py::object JsonToPython(const nlohmann::json& j);
// Numbers, strings, bools, None, lists, tuples and dicts (numpy scalars as their value); a
// TypeError names what cannot be converted.
nlohmann::json PythonToJson(py::handle o);

// A table of named numpy arrays (one row per sample or epoch): c.name, c["name"], c.keys().
struct Columns {
  py::dict arrays;
  size_t rows = 0;
};
py::array_t<double> Column(const std::vector<double>& v);
Columns TrajectoryColumns(const Trajectory& t);

// A recording read into memory, shared (never changed) by every result made from it.
struct PyDrive {
  std::shared_ptr<const Drive> drive;
  // What the inputs held as `info --json` lists it: {"recordings": [...], "input_notes": [...]}
  // (drivers/recording_groups.h); null for a drive not read from files (simulate).
  std::shared_ptr<const nlohmann::json> grouping;
};
// A Drive, a path, or a list of paths -> the drive (read with the default options).
std::shared_ptr<const Drive> DriveArgument(py::handle drive_or_paths);
// The inputs a job names: the files the drive was read from.
std::vector<std::string> DriveInputs(const Drive& d);
// Raises ValueError with the message, or OSError when it is about a file that cannot be opened
// or written (`os_error`).
[[noreturn]] void Raise(const Status& st, bool os_error);

void BindDrive(py::module_& m);
void BindJobs(py::module_& m);
void BindSimulate(py::module_& m);

}  // namespace navfuse::python
