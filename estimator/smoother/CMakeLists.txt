# navfuse::smoother — the factor graph over the whole drive (factors/ and drivers/ below it;
# no output format, no baseline, no simulator).
add_library(navfuse_smoother
  smoother.cc
  field_residual.cc
)
add_library(navfuse::smoother ALIAS navfuse_smoother)
target_compile_features(navfuse_smoother PUBLIC cxx_std_17)
target_link_libraries(navfuse_smoother
  PUBLIC navfuse::estimator_common navfuse::factors Ceres::ceres
  PRIVATE navfuse::build_flags)
