navfuse_test_program(screening_tests
  SOURCES
    ../../test_util.cc
    handedness_test.cc
  LIBS navfuse::screening navfuse::simulation)
