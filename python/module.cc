// The navfuse Python module: the library the command runs, returning numpy arrays and dicts.
#include "python/py_common.h"

PYBIND11_MODULE(navfuse, m) {
  m.doc() =
      "navfuse from Python: read recordings (read), calibrate the magnetometer (calibrate), run "
      "the complementary filter (filter), the factor-graph smoother (smooth, compare) and the "
      "simulator (simulate), over the same library code as the navfuse command. Arrays are "
      "numpy, metrics and options dicts with summary.json's names; Result.write(outdir) writes "
      "the command's files. Drive and Result pickle, so the calls run in parallel processes.";
  navfuse::python::BindDrive(m);
  navfuse::python::BindJobs(m);
  navfuse::python::BindSimulate(m);
}
