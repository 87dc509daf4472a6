# Google Benchmark programs; run from a Release build (see BENCHMARKS.md).
add_executable(bench_parsing parsing_bench.cc)
target_compile_features(bench_parsing PRIVATE cxx_std_17)
target_include_directories(bench_parsing PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_parsing PRIVATE navfuse::drivers benchmark::benchmark)
target_compile_definitions(bench_parsing PRIVATE NAVFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_smoother smoother_bench.cc)
target_compile_features(bench_smoother PRIVATE cxx_std_17)
target_include_directories(bench_smoother PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_smoother PRIVATE navfuse::jobs navfuse::simulation benchmark::benchmark)
# Not a Google Benchmark: accuracy and sigma coverage over simulated seeds (BENCHMARKS.md).
add_executable(smoother_accuracy smoother_accuracy.cc)
target_compile_features(smoother_accuracy PRIVATE cxx_std_17)
target_include_directories(smoother_accuracy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(smoother_accuracy PRIVATE navfuse::jobs navfuse::simulation)
add_executable(smoother_real smoother_real.cc)
target_compile_features(smoother_real PRIVATE cxx_std_17)
target_include_directories(smoother_real PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(smoother_real PRIVATE navfuse::jobs navfuse::simulation)
# The navfuse program run as whole processes (wall, child CPU, peak RSS, MB/s); a benchmark, not a
# test: no add_test. scripts/bench_jobs.sh runs it against an older build.
add_executable(bench_jobs job_bench.cc)
target_compile_features(bench_jobs PRIVATE cxx_std_17)
target_link_libraries(bench_jobs PRIVATE benchmark::benchmark navfuse::build_flags)
target_compile_definitions(bench_jobs PRIVATE NAVFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           NAVFUSE_BIN_DEFAULT="$<TARGET_FILE:navfuse>")
add_dependencies(bench_jobs navfuse)
