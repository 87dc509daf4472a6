navfuse_test_program(smoother_tests
  SOURCES
    ../../test_util.cc
    smoother_test.cc
    field_residual_test.cc
  LIBS navfuse::smoother navfuse::jobs navfuse::simulation)
