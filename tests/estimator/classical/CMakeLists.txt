navfuse_test_program(classical_tests
  SOURCES
    ../../test_util.cc
    mag_calibration_test.cc
    calibration_verdict_test.cc
    body_frame_fit_test.cc
    baseline_test.cc
  LIBS navfuse::classical navfuse::simulation)
