# navfuse::estimator_common — plain types and small helpers every estimator shares: the
# Calibration keys, the local ENU frame, trajectory.csv rows, sample attitude, numeric helpers,
# output text (numbers as printf writes them, fast) and the rows a decimated file keeps.
add_library(navfuse_estimator_common
  calibration.cc
  local_frame.cc
  decimation.cc
  text_output.cc
  trajectory.cc
  attitude.cc
  imu_rate.cc
)
add_library(navfuse::estimator_common ALIAS navfuse_estimator_common)
target_compile_features(navfuse_estimator_common PUBLIC cxx_std_17)
target_include_directories(navfuse_estimator_common PUBLIC ${PROJECT_SOURCE_DIR}
                           ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(navfuse_estimator_common
  PUBLIC navfuse::drivers Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE navfuse::build_flags ${GeographicLib_LIBRARIES})
