cmake_minimum_required(VERSION 3.18)
project(navfuse VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(NAVFUSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NAVFUSE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(NAVFUSE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NAVFUSE_FUZZ "Build the libFuzzer targets (clang only) in tests/fuzz" OFF)
# The Python module (python/): needs pybind11 and Debian's python3 headers; skipped with a
# message when they are missing. The libraries it links are then built position-independent
# (the programs and tests are not).
if(NAVFUSE_SANITIZE OR NAVFUSE_FUZZ)
  set(navfuse_python_default OFF)
else()
  set(navfuse_python_default ON)
endif()
option(NAVFUSE_PYTHON "Build the navfuse Python module into build/python" ${navfuse_python_default})

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)  # mat_reader, mat_table: compressed MAT v5 variables
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(Threads REQUIRED)
# The smoother's sparse Cholesky (estimator/smoother/sparse_cholesky.cc): SuiteSparse's CHOLMOD,
# the library Ceres factors with (libsuitesparse-dev).
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR suitesparse/cholmod.h REQUIRED)

# Programs link matio from the static archives its Debian packages ship (libmatio-dev,
# libhdf5-dev, libaec-dev): the shared libmatio loads HDF5 and through it curl, gnutls, krb5
# and 30 more libraries, about 15 ms of dynamic loading in every navfuse process for the one
# reader of .mat files. The archives are not position-independent: shared objects (the Python
# module) link the shared library.
find_library(NAVFUSE_MATIO_ARCHIVE libmatio.a)
find_library(NAVFUSE_HDF5_ARCHIVE NAMES libhdf5_serial.a libhdf5.a PATH_SUFFIXES hdf5/serial)
find_library(NAVFUSE_SZ_ARCHIVE libsz.a)
find_library(NAVFUSE_AEC_ARCHIVE libaec.a)
add_library(navfuse_matio INTERFACE)
add_library(navfuse::matio ALIAS navfuse_matio)
target_include_directories(navfuse_matio INTERFACE ${MATIO_INCLUDE_DIRS})
if(NAVFUSE_MATIO_ARCHIVE AND NAVFUSE_HDF5_ARCHIVE AND NAVFUSE_SZ_ARCHIVE AND NAVFUSE_AEC_ARCHIVE)
  set(navfuse_matio_archives ${NAVFUSE_MATIO_ARCHIVE} ${NAVFUSE_HDF5_ARCHIVE}
      ${NAVFUSE_SZ_ARCHIVE} ${NAVFUSE_AEC_ARCHIVE} ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS} m)
  set(NAVFUSE_MATIO_STATIC ON)  # tests/apps check the program's libraries
  set(navfuse_program "$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>")
  target_link_libraries(navfuse_matio INTERFACE
    "$<${navfuse_program}:${navfuse_matio_archives}>"
    "$<$<NOT:${navfuse_program}>:PkgConfig::MATIO>")
else()
  message(STATUS "matio: static archives not found, linking the shared library")
  target_link_libraries(navfuse_matio INTERFACE PkgConfig::MATIO)
endif()

# Warnings and sanitizers go through an interface target, not CMAKE_CXX_FLAGS.
add_library(navfuse_build_flags INTERFACE)
add_library(navfuse::build_flags ALIAS navfuse_build_flags)
target_compile_options(navfuse_build_flags INTERFACE -Wall -Wextra)
if(NAVFUSE_SANITIZE)
  target_compile_options(navfuse_build_flags INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(navfuse_build_flags INTERFACE -fsanitize=address,undefined)
  # Under ASan Eigen stops trusting glibc's 16-byte malloc alignment and uses its own aligned
  # malloc, while the (uninstrumented) Ceres library uses plain malloc: matrices allocated in
  # one and freed in the other then overflow. glibc (and ASan's) malloc is 16-byte aligned.
  target_compile_definitions(navfuse_build_flags INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(NAVFUSE_FUZZ)
  # Coverage instrumentation for the code under test; the fuzz programs add the fuzzer main.
  target_compile_options(navfuse_build_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(navfuse_build_flags INTERFACE -fsanitize=address,undefined)
endif()

set(CMAKE_POSITION_INDEPENDENT_CODE ${NAVFUSE_PYTHON})
add_subdirectory(drivers)
add_subdirectory(factors)
add_subdirectory(estimator)
unset(CMAKE_POSITION_INDEPENDENT_CODE)
add_subdirectory(apps)

if(NAVFUSE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(NAVFUSE_PYTHON)
  add_subdirectory(python)  # after enable_testing: its pytest suite is a ctest test
endif()
if(NAVFUSE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(NAVFUSE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
