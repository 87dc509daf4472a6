# The navfuse Python module (pybind11) over the same libraries the command links: built into
# build/python/ beside its type stub, so that PYTHONPATH=build/python python3 finds both.
# Debian's python3 (/usr/bin/python3) and its headers, not another python first on PATH.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the python3 the module is built for")
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "navfuse Python module: skipped (needs pybind11-dev and python3-dev; "
                 "scripts/setup.sh installs them)")
  return()
endif()

pybind11_add_module(navfuse_python MODULE
  module.cc
  py_drive.cc
  py_jobs.cc
  py_json.cc
  py_options.cc
  py_simulate.cc
)
set_target_properties(navfuse_python PROPERTIES
  OUTPUT_NAME navfuse
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_include_directories(navfuse_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(navfuse_python PRIVATE navfuse::drivers navfuse::jobs navfuse::simulation
                      nlohmann_json::nlohmann_json navfuse::build_flags)
configure_file(navfuse.pyi ${PROJECT_BINARY_DIR}/python/navfuse.pyi COPYONLY)

# The pytest suite, one ctest test per file (they run in parallel), label "python".
if(NAVFUSE_BUILD_TESTS)
  foreach(part read jobs examples)
    add_test(NAME python_${part}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${part}.py)
    set_tests_properties(python_${part} PROPERTIES
      LABELS python
      TIMEOUT 1200
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;NAVFUSE_BINARY=$<TARGET_FILE:navfuse>")
  endforeach()
endif()
