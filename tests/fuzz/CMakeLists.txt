# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DNAVFUSE_FUZZ=ON -DNAVFUSE_BUILD_TESTS=OFF
# and run scripts/fuzz.sh. Each reader target is the same program built with a different
# NAVFUSE_FUZZ_FORMAT (see fuzz_reader.cc), which steers the bytes into one format.
set(NAVFUSE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

function(navfuse_fuzz_target name source format)
  add_executable(${name} ${source})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${NAVFUSE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${NAVFUSE_FUZZ_FLAGS})
  target_compile_definitions(${name} PRIVATE NAVFUSE_FUZZ_FORMAT=${format})
  target_link_libraries(${name} PRIVATE navfuse::drivers)
endfunction()

navfuse_fuzz_target(fuzz_sentence fuzz_sentence.cc 0)
navfuse_fuzz_target(fuzz_drive_log fuzz_reader.cc 1)
navfuse_fuzz_target(fuzz_text_log fuzz_reader.cc 2)
navfuse_fuzz_target(fuzz_csv fuzz_reader.cc 3)
navfuse_fuzz_target(fuzz_ros1_bag fuzz_reader.cc 4)
navfuse_fuzz_target(fuzz_mcap fuzz_reader.cc 5)
navfuse_fuzz_target(fuzz_db3 fuzz_reader.cc 6)
navfuse_fuzz_target(fuzz_mat fuzz_reader.cc 7)

# Cuts small valid seeds out of big recordings (scripts/fuzz.sh); not instrumented.
add_executable(make_seeds make_seeds.cc)
target_compile_features(make_seeds PRIVATE cxx_std_17)
target_link_libraries(make_seeds PRIVATE SQLite::SQLite3)
