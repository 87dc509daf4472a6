navfuse_test_program(estimator_common_tests
  SOURCES
    ../../test_util.cc
    decimation_test.cc
    local_frame_test.cc
    text_output_test.cc
    imu_rate_test.cc
    attitude_test.cc
  LIBS navfuse::estimator_common)
