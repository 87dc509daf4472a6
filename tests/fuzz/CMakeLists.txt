# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DNAVFUSE_FUZZ=ON -DNAVFUSE_BUILD_TESTS=OFF
# and run scripts/fuzz.sh. Each reader target is the same program with a different prefix that
# steers the bytes into one format.
set(NAVFUSE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

function(navfuse_fuzz_target name source prefix suffix)
  add_executable(${name} ${source})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${NAVFUSE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${NAVFUSE_FUZZ_FLAGS})
  target_compile_definitions(${name} PRIVATE NAVFUSE_FUZZ_PREFIX="${prefix}"
                                             NAVFUSE_FUZZ_SUFFIX="${suffix}")
  target_link_libraries(${name} PRIVATE navfuse::drivers)
endfunction()

navfuse_fuzz_target(fuzz_sentence fuzz_sentence.cc "" "")
navfuse_fuzz_target(fuzz_drive_log fuzz_reader.cc "# navfuse drive log 1\\n" ".log")
navfuse_fuzz_target(fuzz_text_log fuzz_reader.cc "" ".txt")
navfuse_fuzz_target(fuzz_csv fuzz_reader.cc "" ".csv")
navfuse_fuzz_target(fuzz_ros1_bag fuzz_reader.cc "#ROSBAG V2.0\\n" ".bag")
navfuse_fuzz_target(fuzz_mcap fuzz_reader.cc "\\x89MCAP0\\r\\n" ".mcap")
navfuse_fuzz_target(fuzz_db3 fuzz_reader.cc "" ".db3")
navfuse_fuzz_target(fuzz_mat fuzz_reader.cc "" ".mat")
