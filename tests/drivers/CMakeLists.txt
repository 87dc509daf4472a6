navfuse_test_program(drivers_tests
  SOURCES
    ../test_util.cc
    sentences_test.cc
    drive_log_test.cc
    formats_agree_test.cc
    cdr_test.cc
    ros2_bag_test.cc
    ros_msg_files_test.cc
    ros_message_test.cc
    ros1_bag_test.cc
    csv_reader_test.cc
    mat_reader_test.cc
    mat_table_test.cc
    serial_test.cc
    record_replay_test.cc
    fuzz_regressions_test.cc
    time_order_test.cc
    repeated_lines_test.cc
    recording_groups_test.cc
    pending_read_test.cc
    decimal_test.cc
    fixed_decimal_test.cc
    vnymr_memo_test.cc
    decompress_test.cc
  LIBS navfuse::drivers SQLite::SQLite3 PkgConfig::LZ4 PkgConfig::ZSTD
       BZip2::BZip2 navfuse::matio ZLIB::ZLIB)
