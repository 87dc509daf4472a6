# The navfuse program: argument handling only; the work is in the libraries.
add_executable(navfuse
  navfuse.cc
  common.cc
  cmd_info.cc
  cmd_import.cc
  cmd_record.cc
  cmd_replay.cc
  cmd_simulate.cc
  cmd_calibrate.cc
  cmd_filter.cc
  cmd_smooth.cc
  vn100_send.cc
  verdict_flags.cc
)
target_compile_features(navfuse PRIVATE cxx_std_17)
target_include_directories(navfuse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(navfuse PRIVATE navfuse::drivers navfuse::jobs navfuse::simulation CLI11::CLI11
                      nlohmann_json::nlohmann_json navfuse::build_flags)
