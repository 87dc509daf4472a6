navfuse_test_program(simulation_tests
  SOURCES
    ../../test_util.cc
    simulator_test.cc
    faults_test.cc
  LIBS navfuse::simulation navfuse::jobs)
