# navfuse::smoother — the factor graph over the whole drive (factors/ and drivers/ below it;
# no output format, no baseline, no simulator). One file per step, in the order RunSmoother
# (smoother.cc) runs them.
add_library(navfuse_smoother
  smoother.cc
  imu_rate_options.cc
  prepared_drive.cc
  gps_altitude.cc
  gyro_pitch.cc
  knot_increments.cc
  stops.cc
  initial_state.cc
  problem_builder.cc
  held_blocks.cc
  solve.cc
  lm_solver.cc
  normal_equations.cc
  sparse_cholesky.cc
  noise_adaptation.cc
  solution.cc
  marginals.cc
  selected_inverse.cc
  outages.cc
  field_residual.cc
)
add_library(navfuse::smoother ALIAS navfuse_smoother)
target_compile_features(navfuse_smoother PUBLIC cxx_std_17)
target_link_libraries(navfuse_smoother
  PUBLIC navfuse::estimator_common navfuse::factors Ceres::ceres
  PRIVATE ${CHOLMOD_LIBRARY}
  PRIVATE navfuse::build_flags)
