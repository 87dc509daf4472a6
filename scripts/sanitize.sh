#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer: builds into build-asan/
# with gcc and -DNAVFUSE_SANITIZE=ON (see navfuse::build_flags in the top CMakeLists.txt), then
# runs ctest there, all but the tests that solve whole simulated drives (labels "accuracy" and
# "drive", tests/CMakeLists.txt), which the release suite runs once. The end-to-end tests that
# run the navfuse program on a simulated 10-minute drive (PipelineTest) and the short drives of
# the smoother's and the fault tests run sanitized. Any sanitizer report fails its test.
# NAVFUSE_SANITIZE_JOBS: build and test jobs (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${NAVFUSE_SANITIZE_JOBS:-$(nproc)}"

# -O1 with line tables: the suite stays a few minutes under ASan and the build is lighter than
# -O2 -g; stack traces still name file and line.
source scripts/ccache.sh
start=$SECONDS
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${NAVFUSE_LAUNCHER[@]}" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DNAVFUSE_SANITIZE=ON -DNAVFUSE_PYTHON=OFF \
  -DNAVFUSE_BUILD_BENCH=OFF > build-asan.configure.log 2>&1 || {
  cat build-asan.configure.log
  exit 1
}
rm -f build-asan.configure.log
cmake --build build-asan -j"$jobs"
echo "sanitize: built build-asan ($((SECONDS - start)) s)"

# halt_on_error: the first report ends the test program with an error, so its test fails.
# detect_leaks: LeakSanitizer at exit. UBSan cannot recover (-fno-sanitize-recover=undefined).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:detect_stack_use_after_return=0:strict_init_order=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# Tests that time real serial links (ptys at 20x speed) can miss a deadline under ASan's
# slowdown: a failing test gets one more run; a sanitizer report fails it both times.
start=$SECONDS
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 1200 --repeat until-pass:2 \
  --label-exclude "accuracy|drive"
echo "sanitize: the suite passed under ASan and UBSan ($((SECONDS - start)) s)"
