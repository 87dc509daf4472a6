# navfuse::jobs — calibrate, filter, smooth and compare as whole jobs: the only place that
# strings the parts together.
add_library(navfuse_jobs
  calibrate_job.cc
  compute_job.cc
  drive_preparation.cc
  filter_job.cc
  initial_values.cc
  input_check.cc
  job_files.cc
  job_request.cc
  smooth_job.cc
)
add_library(navfuse::jobs ALIAS navfuse_jobs)
target_compile_features(navfuse_jobs PUBLIC cxx_std_17)
target_link_libraries(navfuse_jobs
  PUBLIC navfuse::outputs navfuse::screening navfuse::smoother navfuse::classical
  PRIVATE navfuse::build_flags Threads::Threads)
