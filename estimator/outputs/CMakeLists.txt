# navfuse::outputs — summary.json, trajectory.csv, calibration exports, map tracks, the report
# and its SVG figures, the comparison table and the terminal text: everything a job hands the
# user, shaped from its results.
add_library(navfuse_outputs
  summary.cc
  exports.cc
  svg_plot.cc
  report.cc
  report_figures.cc
  report_flags.cc
  report_headline.cc
  comparison.cc
  export_choice.cc
  provenance.cc
  map_tracks.cc
  report_data.cc
  job_report.cc
  smoother_metrics.cc
  terminal_text.cc
)
add_library(navfuse::outputs ALIAS navfuse_outputs)
target_compile_features(navfuse_outputs PUBLIC cxx_std_17)
target_link_libraries(navfuse_outputs
  PUBLIC navfuse::classical navfuse::smoother
  PRIVATE navfuse::build_flags)
