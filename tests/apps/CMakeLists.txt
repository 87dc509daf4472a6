navfuse_test_program(apps_tests
  SOURCES
    ../test_util.cc
    cli_test.cc
    import_test.cc
    pipeline_test.cc
    report_layout_test.cc
    verdict_test.cc
    inputs_test.cc
    msg_path_test.cc
    linking_test.cc
    large_pages_test.cc
  LIBS navfuse::drivers SQLite::SQLite3
  ONE_PROCESS PipelineTest.*
  DRIVE ReportLayout.*)
target_compile_definitions(apps_tests PRIVATE
  NAVFUSE_MATIO_STATIC=$<BOOL:${NAVFUSE_MATIO_STATIC}>)
