# navfuse::jobs — calibrate, filter, smooth and compare as whole jobs: the only place that
# strings the parts together.
add_library(navfuse_jobs
  initial_values.cc
  pipeline.cc
)
add_library(navfuse::jobs ALIAS navfuse_jobs)
target_compile_features(navfuse_jobs PUBLIC cxx_std_17)
target_link_libraries(navfuse_jobs
  PUBLIC navfuse::outputs navfuse::screening navfuse::smoother navfuse::classical
  PRIVATE navfuse::build_flags)
