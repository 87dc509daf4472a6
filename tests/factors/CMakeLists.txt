navfuse_test_program(factors_tests
  SOURCES
    ../test_util.cc
    whitening_test.cc
    gyro_integration_factor_test.cc
    accel_velocity_factor_test.cc
    lateral_accel_factor_test.cc
    kinematics_factor_test.cc
    gps_position_factor_test.cc
    gps_velocity_factor_test.cc
    magnetometer_factor_test.cc
    prior_and_stationary_factors_test.cc
  LIBS navfuse::factors)
