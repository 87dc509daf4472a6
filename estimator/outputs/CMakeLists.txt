# navfuse::outputs — summary.json, trajectory.csv, calibration exports, map tracks, the report
# and its SVG figures.
add_library(navfuse_outputs
  summary.cc
  exports.cc
  svg_plot.cc
  report.cc
)
add_library(navfuse::outputs ALIAS navfuse_outputs)
target_compile_features(navfuse_outputs PUBLIC cxx_std_17)
target_link_libraries(navfuse_outputs
  PUBLIC navfuse::classical navfuse::smoother
  PRIVATE navfuse::build_flags)
