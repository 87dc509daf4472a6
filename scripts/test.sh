#!/usr/bin/env bash
# The whole test suite (README Quick start, second command, after setup.sh; .ci/run runs it):
#   1. the suite on the release build (ctest in build/, which setup.sh made), every test;
#   2. the suite under AddressSanitizer + UBSan, all but the whole-drive tests (labels
#      "accuracy" and "drive"; scripts/sanitize.sh, build-asan/);
#   3. a bounded libFuzzer run of every reader (scripts/fuzz.sh, NAVFUSE_FUZZ_SECONDS each).
# NAVFUSE_TEST_QUICK=1 runs step 1 only (the edit-compile-test loop). Stops at the first failure.
# Ends with each stage's duration.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stages=()
stage() {  # stage NAME COMMAND...: runs it and records how long it took
  local name=$1 t0=$SECONDS
  shift
  "$@"
  stages+=("$(printf '%-24s %5d s' "$name" $((SECONDS - t0)))")
}
durations() {
  echo "test: stage durations"
  for s in "${stages[@]}"; do echo "  $s"; done
  printf '  %-24s %5d s\n' "total" $((SECONDS - start))
}
trap durations EXIT

stage "release suite" ctest --test-dir build --output-on-failure -j2
echo "test: release suite passed"
[ "${NAVFUSE_TEST_QUICK:-0}" = 1 ] && exit 0
stage "sanitizer suite" ./scripts/sanitize.sh
echo "test: sanitizer suite passed"
stage "fuzzing" ./scripts/fuzz.sh
echo "test: fuzzing found nothing; all passed"
