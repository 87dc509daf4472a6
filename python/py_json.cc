// JSON to and from Python objects, through Python's json module (the one place both meet).
#include "python/py_common.h"

namespace navfuse::python {

py::object JsonToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json PythonToJson(py::handle o) {
  // numpy scalars and arrays arrive by their .item() / .tolist(); anything else is a TypeError.
  const py::object as_plain =
      py::module_::import("builtins")
          .attr("eval")(
              "lambda x: x.tolist() if hasattr(x, 'tolist') else (_ for _ in ()).throw("
              "TypeError(f'{type(x).__name__} is not an option value'))");
  const std::string text =
      py::module_::import("json")
          .attr("dumps")(o, py::arg("default") = as_plain, py::arg("allow_nan") = false)
          .cast<std::string>();
  return nlohmann::json::parse(text, nullptr, true, false);
}

}  // namespace navfuse::python
