# navfuse::estimator — the classical pipeline, the simulator, problem building, solving, outputs.
add_library(navfuse_estimator
  local_frame.cc
  calibration.cc
  trajectory.cc
  mag_calibration.cc
  baseline.cc
  summary.cc
  simulator.cc
  smoother.cc
  field_residual.cc
  exports.cc
  svg_plot.cc
  report.cc
  faults.cc
  screening.cc
  pipeline.cc
)
add_library(navfuse::estimator ALIAS navfuse_estimator)
target_compile_features(navfuse_estimator PUBLIC cxx_std_17)
target_include_directories(navfuse_estimator PUBLIC ${PROJECT_SOURCE_DIR} ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(navfuse_estimator
  PUBLIC navfuse::drivers navfuse::factors Eigen3::Eigen Ceres::ceres nlohmann_json::nlohmann_json
  PRIVATE navfuse::build_flags ${GeographicLib_LIBRARIES})
