navfuse_test_program(outputs_tests
  SOURCES
    ../../test_util.cc
    exports_test.cc
    map_tracks_test.cc
    option_fields_test.cc
    report_first_screen_test.cc
    report_test.cc
    comparison_test.cc
    export_choice_test.cc
    terminal_text_test.cc
  LIBS navfuse::outputs)
