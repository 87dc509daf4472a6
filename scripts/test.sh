#!/usr/bin/env bash
# The whole test suite (README Quick start, second command, after setup.sh; .ci/run runs it):
#   1. the suite on the release build (ctest in build/, which setup.sh made);
#   2. the same suite under AddressSanitizer + UBSan (scripts/sanitize.sh, build-asan/);
#   3. a bounded libFuzzer run of every reader (scripts/fuzz.sh, NAVFUSE_FUZZ_SECONDS each).
# NAVFUSE_TEST_QUICK=1 runs step 1 only (the edit-compile-test loop). Stops at the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
ctest --test-dir build --output-on-failure -j2
echo "test: release suite passed ($((SECONDS - start)) s)"
[ "${NAVFUSE_TEST_QUICK:-0}" = 1 ] && exit 0
./scripts/sanitize.sh
echo "test: sanitizer suite passed ($((SECONDS - start)) s)"
./scripts/fuzz.sh
echo "test: fuzzing found nothing ($((SECONDS - start)) s); all passed"
