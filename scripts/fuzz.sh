#!/usr/bin/env bash
# Bounded libFuzzer runs of every parser and reader (issue 8). Builds the targets with clang
# into build-fuzz/, seeds each from the project's simulated drive and test data and, where
# present, from the real recordings in ../shared/datasets (read, never copied into the
# project), then fuzzes each for NAVFUSE_FUZZ_SECONDS (default 60), NAVFUSE_FUZZ_JOBS targets
# at a time (default: the number of cores). Exits non-zero if any target finds a crash, leak,
# timeout or out-of-memory input; those inputs are kept in build-fuzz/findings/.
# Needs clang and libclang-rt-14-dev (scripts/test-packages.txt; scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds="${NAVFUSE_FUZZ_SECONDS:-60}"
jobs="${NAVFUSE_FUZZ_JOBS:-$(nproc)}"
shared="${NAVFUSE_SHARED_DATASETS:-../shared/datasets}"
for tool in clang clang++ cmake ninja; do
  command -v "$tool" > /dev/null || { echo "fuzz: $tool not found (run scripts/setup.sh)"; exit 1; }
done

source scripts/ccache.sh
start=$SECONDS
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "${NAVFUSE_LAUNCHER[@]}" \
  -DNAVFUSE_FUZZ=ON -DNAVFUSE_PYTHON=OFF -DNAVFUSE_BUILD_TESTS=OFF -DNAVFUSE_BUILD_BENCH=OFF > build-fuzz.configure.log \
  2>&1 || { cat build-fuzz.configure.log; exit 1; }
rm -f build-fuzz.configure.log
targets=(fuzz_sentence fuzz_drive_log fuzz_text_log fuzz_csv fuzz_ros1_bag fuzz_mcap fuzz_db3 fuzz_mat)
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}" make_seeds
echo "fuzz: built build-fuzz ($((SECONDS - start)) s)"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for t in "${targets[@]}"; do mkdir -p "$work/corpus/$t"; done
# seed TARGET FILE [BYTES] [SKIP]: BYTES of FILE after SKIP bytes (the prefix the target adds).
seed() {
  local n="${3:-4096}" skip="${4:-0}"
  [ -f "$2" ] || return 0
  dd if="$2" of="$work/corpus/$1/$(basename "$2").$skip.$n.seed" iflag=skip_bytes,count_bytes \
    skip="$skip" count="$n" status=none
}
# lines TARGET NAME: the standard input, one seed.
lines() { cat > "$work/corpus/$1/$2.seed"; }

if [ ! -d "$shared" ]; then
  echo "fuzz: warning: $shared absent (set NAVFUSE_SHARED_DATASETS): the bag, MCAP, .db3 and" \
    ".mat targets start without seeds and reach little of their readers"
fi
default=datasets/default/drive.log
magic_log=22  # "# navfuse drive log 1\n", added by fuzz_drive_log
if [ -f "$default" ]; then
  # Sentences: some of each kind, one per seed, without the drive log's time and source.
  { grep -m 20 ' imu ' "$default"; grep -m 20 ' gps ' "$default"; } | sed 's/^[^$]*//' |
    split -l 1 - "$work/corpus/fuzz_sentence/s"
  seed fuzz_drive_log "$default" 6000 "$magic_log"
  # A stretch with both IMU and GPS lines (the first GPS fix comes after 1 s of IMU).
  { sed -n '3,40p' "$default"; grep -m 6 ' gps ' "$default"; } | lines fuzz_drive_log mixed
  { sed -n '3,40p' "$default"; grep -m 6 ' gps ' "$default"; } | sed 's/^[^$]*//' |
    lines fuzz_text_log bare
  { sed -n '3,40p' "$default"; grep -m 6 ' gps ' "$default"; } | cut -d' ' -f1,3 |
    lines fuzz_text_log stamped
fi
for f in datasets/testdata/csv/*.csv; do seed fuzz_csv "$f" 8192; done
seed fuzz_text_log "$shared/nu-s24-freecode23/circle/circle_gps.txt"
seed fuzz_csv "$shared/nu-s24-freecode23/circle/circle_imu.csv"
seed fuzz_csv "$shared/nu-s24-freecode23/circle/circle_gps.csv"
seed fuzz_csv "$shared/nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv" 8192
seed fuzz_csv "$shared/nu-f23-muhammadrafikh-circles/data_going_in_circles/gps.csv" 8192
seed fuzz_csv "$shared/nu-f25-rhoque-circles/imugoing_in_circles1.csv" 8192
seed fuzz_csv "$shared/nu-f25-rhoque-circles/gpsgoing_in_circles1.csv" 8192
magic_bag=13  # "#ROSBAG V2.0\n", added by fuzz_ros1_bag
seed fuzz_ros1_bag "$shared/nu-s24-freecode23/circle/circle_gps.bag" 65536 "$magic_bag"
seed fuzz_ros1_bag "$shared/nu-s24-freecode23/circle/circle_imu.bag" 65536 "$magic_bag"
seed fuzz_ros1_bag "$shared/nu-f23-muhammadrafikh-circles/data_going_in_circles.bag" 65536 \
  "$magic_bag"
magic_mcap=8  # "\x89MCAP0\r\n", added by fuzz_mcap
# MCAP keeps messages in chunks of ~800 kB and a cut .db3 is malformed: cut valid small files.
cut() {  # cut KIND TARGET FILE PER_CHANNEL SKIP
  [ -f "$3" ] || return 0
  build-fuzz/tests/fuzz/make_seeds "$1" "$3" "$work/$(basename "$3").$4" "$4"
  seed "$2" "$work/$(basename "$3").$4" 65536 "$5"
}
mcap="$shared/nu-f25-rhoque-circles/going_in_circles1/going_in_circles1_0.mcap"
cut mcap fuzz_mcap "$mcap" 4 "$magic_mcap"
cut mcap fuzz_mcap "$mcap" 30 "$magic_mcap"
seed fuzz_mcap "$mcap" 65536 "$magic_mcap"
magic_db3=16  # "SQLite format 3\0", added by fuzz_db3
db3="$shared/nu-f24-shrirag10/data_going_in_circles.bag/data_going_in_circles.bag_0.db3"
cut db3 fuzz_db3 "$db3" 4 "$magic_db3"
cut db3 fuzz_db3 "$db3" 20 "$magic_db3"
seed fuzz_mat "$shared/nu-s19-makiseyuki/testdrive_gps.mat" 65536
seed fuzz_mat "$shared/nu-f22-rahulkumar/gpsdriving1.mat" 65536
seed fuzz_mat "$shared/nu-f24-shrirag10/circles.mat" 16384
if [ -f "$shared/nu-s24-freecode23/circle/circle_gps.txt" ]; then
  head -n 50 "$shared/nu-s24-freecode23/circle/circle_gps.txt" |
    split -l 1 - "$work/corpus/fuzz_sentence/g"
fi

# UBSan errors must stop the run (clang's -fsanitize=undefined recovers by default).
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1"
declare -A seeds=()
for t in "${targets[@]}"; do seeds[$t]=$(find "$work/corpus/$t" -type f | wc -l); done
findings="$root/build-fuzz/findings"
mkdir -p "$findings"
declare -A runs=([fuzz_sentence]=5000000 [fuzz_drive_log]=100000 [fuzz_text_log]=50000
  [fuzz_csv]=50000 [fuzz_ros1_bag]=29000 [fuzz_mcap]=30000 [fuzz_db3]=29000 [fuzz_mat]=25000)
run() {  # run TARGET: fuzz it in its own folder; the log says how it went
  local t=$1 dir="$work/run/$1"
  mkdir -p "$dir"
  # A fixed seed and at most runs[t] inputs (about what one loaded core gets through in 60 s)
  # make a run repeatable for one build and one seed corpus. Another build path, or the shared
  # datasets present or absent, explores other inputs: CI once found a libmatio allocation
  # that the local run had not. Such a finding is fixed in the reader, never by the bound.
  # Exploring: NAVFUSE_FUZZ_SEED=0 (libFuzzer picks one) NAVFUSE_FUZZ_RUNS=-1 (no bound), and a
  # longer NAVFUSE_FUZZ_SECONDS.
  local n="${NAVFUSE_FUZZ_RUNS:-${runs[$t]}}"
  (cd "$dir" && "$root/build-fuzz/tests/fuzz/$t" -max_total_time="$seconds" \
    -seed="${NAVFUSE_FUZZ_SEED:-1}" -runs="$n" \
    -max_len=65536 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/$t-" "$work/corpus/$t" > "$work/$t.log" 2>&1)
}
failed=0
report() {  # report TARGET RC
  local t=$1 rc=$2 execs inited done_line
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log")
  inited=$(grep -m 1 -o 'INITED cov: [0-9]* ft: [0-9]*' "$work/$t.log" || true)
  done_line=$(grep -o 'cov: [0-9]* ft: [0-9]* corp: [0-9]*/[^ ]*' "$work/$t.log" | tail -n 1 || true)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t FAILED (exit $rc); inputs in $findings"
    grep -v '^#[0-9]' "$work/$t.log" | tail -n 60
    failed=1
  else
    echo "fuzz: $t ok: ${execs:-?} execs, ${seeds[$t]} seed files, seeds ${inited#INITED }," \
      "end ${done_line}"
  fi
}
# A pool of $jobs fuzzers at a time; each reports when it ends (wait -p: bash 5.1).
declare -A names=()
reap() {
  local pid rc=0
  wait -n -p pid || rc=$?
  report "${names[$pid]}" "$rc"
  unset "names[$pid]"
}
for t in "${targets[@]}"; do
  while [ "${#names[@]}" -ge "$jobs" ]; do reap; done
  echo "fuzz: $t for ${seconds} s"
  run "$t" &
  names[$!]=$t
done
while [ "${#names[@]}" -gt 0 ]; do reap; done
exit $failed
