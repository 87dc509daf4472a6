navfuse_test_program(jobs_tests
  SOURCES
    ../../test_util.cc
    input_check_test.cc
    job_request_test.cc
    low_rate_imu_test.cc
    smooth_job_test.cc
  LIBS navfuse::jobs navfuse::simulation
  DRIVE LowRateImu.*)
