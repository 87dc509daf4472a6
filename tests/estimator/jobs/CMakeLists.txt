navfuse_test_program(jobs_tests
  SOURCES
    ../../test_util.cc
    input_check_test.cc
    job_request_test.cc
  LIBS navfuse::jobs)
