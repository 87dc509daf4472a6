navfuse_test_program(estimator_tests
  SOURCES
    ../test_util.cc
    local_frame_test.cc
    mag_calibration_test.cc
    baseline_test.cc
    simulator_test.cc
    exports_test.cc
    report_test.cc
    smoother_test.cc
    field_residual_test.cc
    faults_test.cc
  LIBS navfuse::estimator)
