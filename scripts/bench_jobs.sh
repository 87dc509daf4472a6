#!/usr/bin/env bash
# Before/after timing of whole navfuse jobs (bench/job_bench.cc) in one run:
#   scripts/bench_jobs.sh [REF] [bench_jobs options...]
# builds navfuse at REF (default origin/main if it exists, else HEAD^) in a clean git worktree
# (build-before/src, release, through ccache; removed on exit, the program kept as
# build-before/navfuse), builds bench_jobs and navfuse of this tree (uncommitted changes included)
# in build/ as setup.sh does, and runs every job for both, interleaved, 5 repetitions
# (NAVFUSE_BENCH_REPETITIONS). Prints the medians; all aggregates go to build-before/jobs.json.
# NAVFUSE_BIN_BEFORE=/path/to/navfuse skips building REF and times that program instead.
# NAVFUSE_BENCH_JOBS: build jobs (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs="${NAVFUSE_BENCH_JOBS:-$(nproc)}"
reps="${NAVFUSE_BENCH_REPETITIONS:-5}"

ref=""
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  ref=$1
  shift
elif git rev-parse -q --verify origin/main > /dev/null; then
  ref=origin/main
else
  ref=HEAD^
fi

source scripts/ccache.sh
mkdir -p build-before
src="$root/build-before/src"
remove_worktree() {
  if [ -d "$src" ]; then git worktree remove --force "$src" || rm -rf "$src"; fi
  git worktree prune
}

# The old program: the build sits inside the worktree, as build/ in a clone, so that ccache
# (CCACHE_BASEDIR is the source root) reuses what any clone compiled from the same sources.
build_before() {
  local sha
  sha=$(git rev-parse --verify "$ref^{commit}")
  remove_worktree
  trap remove_worktree EXIT
  git worktree add -q --detach "$src" "$sha"
  echo "bench_jobs: building navfuse at $ref ($(git log -1 --format='%h %s' "$sha" | cut -c1-72))"
  (
    cd "$src"
    export CCACHE_BASEDIR="$src"
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${NAVFUSE_LAUNCHER[@]}" \
      -DNAVFUSE_BUILD_TESTS=OFF -DNAVFUSE_BUILD_BENCH=OFF > build.configure.log 2>&1 || {
      cat build.configure.log
      exit 1
    }
    cmake --build build -j"$jobs" --target navfuse
  )
  cp "$src/build/apps/navfuse" build-before/navfuse
  remove_worktree
  trap - EXIT
}

start=$SECONDS
if [ -z "${NAVFUSE_BIN_BEFORE:-}" ]; then
  build_before
  export NAVFUSE_BIN_BEFORE="$root/build-before/navfuse"
fi
echo "bench_jobs: building bench_jobs and navfuse of this tree in build/"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${NAVFUSE_LAUNCHER[@]}" \
  > build.configure.log 2>&1 || {
  cat build.configure.log
  exit 1
}
rm -f build.configure.log
cmake --build build -j"$jobs" --target bench_jobs
echo "bench_jobs: built ($((SECONDS - start)) s); before: $NAVFUSE_BIN_BEFORE, after: build/apps/navfuse"

unset NAVFUSE_BIN
build/bench/bench_jobs --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true --benchmark_color=false \
  --benchmark_out=build-before/jobs.json --benchmark_out_format=json \
  "$@" | tee build-before/jobs.txt
echo
# Random interleaving reports the jobs in random order: one line each, sorted by name.
echo "bench_jobs: medians of $reps, by name (wall time, then the parent's CPU time, iterations;"
echo "cpu_s = user_s + sys_s, peak_rss_mb and cpu_MB/s are the child's; MB/s is per second of wall)"
if [ "$reps" -gt 1 ]; then pattern='_median'; else pattern='/real_time '; fi
grep -E "$pattern" build-before/jobs.txt | sort
