# navfuse::drivers — bytes to samples: sentence parsers, recording readers, serial devices.
add_library(navfuse_drivers
  format.cc
  sentences.cc
  vnymr_memo.cc
  drive.cc
  repeated_lines.cc
  drive_builder.cc
  pending_read.cc
  field_picker.cc
  drive_log.cc
  text_file.cc
  text_log.cc
  recording.cc
  recording_groups.cc
  info.cc
  csv_reader.cc
  mat_reader.cc
  mat_table.cc
  ros_message.cc
  decompress.cc
  ros1_bag.cc
  cdr.cc
  ros2_sqlite.cc
  mcap_reader.cc
  ros_known_types.cc
  msg_files.cc
  raw_sentences.cc
  serial_port.cc
  vn100_driver.cc
  nmea_gps_driver.cc
  recorder.cc
  replayer.cc
)
add_library(navfuse::drivers ALIAS navfuse_drivers)
target_compile_features(navfuse_drivers PUBLIC cxx_std_17)
target_include_directories(navfuse_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(navfuse_drivers
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE navfuse::build_flags BZip2::BZip2 PkgConfig::LZ4 PkgConfig::ZSTD navfuse::matio
          SQLite::SQLite3 Threads::Threads ZLIB::ZLIB)
