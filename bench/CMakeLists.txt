# Google Benchmark programs; run from a Release build (see BENCHMARKS.md).
add_executable(bench_parsing parsing_bench.cc)
target_compile_features(bench_parsing PRIVATE cxx_std_17)
target_include_directories(bench_parsing PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_parsing PRIVATE navfuse::drivers benchmark::benchmark)
target_compile_definitions(bench_parsing PRIVATE NAVFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
