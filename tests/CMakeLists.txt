# One test program per source folder; each lists its test files.
include(GoogleTest)

# Real recordings live beside the project, never inside it (they are not ours).
set(NAVFUSE_SHARED_DATASETS "${PROJECT_SOURCE_DIR}/../shared/datasets" CACHE PATH
    "Folder of third-party recordings read by tests (skipped when absent)")

# navfuse_test_program(NAME SOURCES ... LIBS ... [ONE_PROCESS filter ...] [DRIVE filter ...]
#                      [ACCURACY Suite.Test ...])
# One GoogleTest program; each test is a ctest test of its own, except:
#  - each ONE_PROCESS gtest filter (e.g. PipelineTest.*) runs as one ctest test, so that the
#    suite's fixture (a simulated drive, a solve) is made once, not once per test process;
#    being long, these start first (COST) so that the short tests fill the other core;
#  - the ACCURACY tests, which solve long simulated drives to check accuracy targets, run
#    together as one ctest test labelled "accuracy" (sharing their solved drives);
#  - the DRIVE tests (gtest filters), each solving a whole simulated drive end to end, carry
#    the label "drive".
# The release suite runs every test; the sanitizer pass (scripts/sanitize.sh) leaves out the
# "accuracy" and "drive" labels, whose code paths its short end-to-end drives still cover.
function(navfuse_test_program name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ONE_PROCESS;DRIVE;ACCURACY" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    NAVFUSE_SHARED_DATASETS="${NAVFUSE_SHARED_DATASETS}"
    NAVFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    NAVFUSE_BINARY="$<TARGET_FILE:navfuse>")
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
                        navfuse::build_flags)
  foreach(filter ${T_ONE_PROCESS})
    add_test(NAME ${name}:${filter} COMMAND ${name} --gtest_filter=${filter})
    set_tests_properties(${name}:${filter} PROPERTIES TIMEOUT 1200 COST 1000)
  endforeach()
  if(T_ACCURACY)
    list(JOIN T_ACCURACY ":" accuracy_filter)
    add_test(NAME ${name}:accuracy COMMAND ${name} --gtest_filter=${accuracy_filter})
    set_tests_properties(${name}:accuracy PROPERTIES TIMEOUT 1800 LABELS accuracy COST 2000)
  endif()
  if(T_DRIVE)
    list(JOIN T_DRIVE ":" drive_filter)
    gtest_discover_tests(${name} TEST_FILTER "${drive_filter}" DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 LABELS drive)
  endif()
  set(grouped ${T_ONE_PROCESS} ${T_ACCURACY} ${T_DRIVE})
  if(grouped)
    list(JOIN grouped ":" grouped_filter)
    gtest_discover_tests(${name} TEST_FILTER "-${grouped_filter}" DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

add_subdirectory(drivers)
add_subdirectory(factors)
add_subdirectory(estimator)
add_subdirectory(apps)

# Tests that run the navfuse program need it built first. Library test programs do not wait for
# it, so that one folder's broken build does not stop another's tests.
# (Configure with -DNAVFUSE_TESTS_NEED_BINARY=OFF to build one folder's tests on their own.)
option(NAVFUSE_TESTS_NEED_BINARY "Test programs depend on the navfuse program" ON)
foreach(t apps_tests drivers_tests estimator_common_tests classical_tests screening_tests
          simulation_tests smoother_tests outputs_tests)
  if(TARGET ${t} AND NAVFUSE_TESTS_NEED_BINARY)
    add_dependencies(${t} navfuse)
  endif()
endforeach()
