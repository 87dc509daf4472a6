# navfuse::simulation — synthetic drives with known truth, and fault injection.
add_library(navfuse_simulation
  simulator.cc
  route.cc
  truth_output.cc
  faults.cc
)
add_library(navfuse::simulation ALIAS navfuse_simulation)
target_compile_features(navfuse_simulation PUBLIC cxx_std_17)
target_link_libraries(navfuse_simulation
  PUBLIC navfuse::estimator_common
  PRIVATE navfuse::build_flags)
