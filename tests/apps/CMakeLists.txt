navfuse_test_program(apps_tests
  SOURCES
    ../test_util.cc
    cli_test.cc
    import_test.cc
    pipeline_test.cc
    report_layout_test.cc
    verdict_test.cc
    inputs_test.cc
  LIBS navfuse::drivers
  ONE_PROCESS PipelineTest.*
  DRIVE ReportLayout.*)
