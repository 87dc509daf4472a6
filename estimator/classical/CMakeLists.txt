# navfuse::classical — the lab's method: circles finding and ellipse/ellipsoid calibration,
# complementary filter, integrated velocity, dead reckoning, least-squares x_c.
add_library(navfuse_classical
  mag_calibration.cc
  calibration_verdict.cc
  body_frame_fit.cc
  baseline.cc
  baseline_metrics.cc
  baseline_csv.cc
  series.cc
)
add_library(navfuse::classical ALIAS navfuse_classical)
target_compile_features(navfuse_classical PUBLIC cxx_std_17)
target_link_libraries(navfuse_classical
  PUBLIC navfuse::estimator_common
  PRIVATE navfuse::build_flags Threads::Threads)
