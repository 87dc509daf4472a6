#!/usr/bin/env bash
# Bounded libFuzzer runs of every parser and reader (issue 8). Builds the targets with clang
# into build-fuzz/, seeds each from the project's simulated drive and, where present, from the
# real recordings in ../shared/datasets (read, never copied into the project), then fuzzes each
# for NAVFUSE_FUZZ_SECONDS (default 60). Exits non-zero if any target finds a crash.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${NAVFUSE_FUZZ_SECONDS:-60}"
shared="../shared/datasets"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DNAVFUSE_FUZZ=ON -DNAVFUSE_BUILD_TESTS=OFF -DNAVFUSE_BUILD_BENCH=OFF > /dev/null
targets=(fuzz_sentence fuzz_drive_log fuzz_text_log fuzz_csv fuzz_ros1_bag fuzz_mcap fuzz_db3 fuzz_mat)
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seed() {  # seed TARGET FILE [BYTES] [SKIP]: a seed from the head of FILE, minus a prefix
  local dir="$work/corpus/$1" n="${3:-4096}" skip="${4:-0}"
  mkdir -p "$dir"
  [ -f "$2" ] || return 0
  tail -c +"$((skip + 1))" "$2" | head -c "$n" > "$dir/$(basename "$2").seed"
}
default=datasets/default/drive.log
for t in "${targets[@]}"; do mkdir -p "$work/corpus/$t"; done
if [ -f "$default" ]; then
  grep -m 50 '\$' "$default" | sed 's/^[^$]*//' | split -l 1 - "$work/corpus/fuzz_sentence/s"
  seed fuzz_drive_log "$default" 6000 22
  seed fuzz_text_log "$default" 6000
fi
seed fuzz_text_log "$shared/nu-s24-freecode23/circle/circle_gps.txt"
seed fuzz_csv "$shared/nu-s24-freecode23/circle/circle_imu.csv"
seed fuzz_csv "$shared/nu-s24-freecode23/circle/circle_gps.csv"
seed fuzz_csv "$shared/nu-f23-muhammadrafikh-circles/data_going_in_circles/imu.csv" 8192
seed fuzz_csv "$shared/nu-f25-rhoque-circles/imugoing_in_circles1.csv" 8192
seed fuzz_ros1_bag "$shared/nu-s24-freecode23/circle/circle_gps.bag" 16384 13
seed fuzz_mcap "$shared/nu-f25-rhoque-circles/going_in_circles1/going_in_circles1_0.mcap" 16384 8
seed fuzz_db3 "$shared/nu-f24-shrirag10/data_going_in_circles.bag/data_going_in_circles.bag_0.db3" 65536
seed fuzz_mat "$shared/nu-s19-makiseyuki/testdrive_gps.mat" 34328
seed fuzz_mat "$shared/nu-f24-shrirag10/circles.mat" 16384
if [ -f "$shared/nu-s24-freecode23/circle/circle_gps.txt" ]; then
  head -n 50 "$shared/nu-s24-freecode23/circle/circle_gps.txt" | split -l 1 - "$work/corpus/fuzz_sentence/g"
fi

failed=0
for t in "${targets[@]}"; do
  echo "fuzz: $t for ${seconds} s"
  if ! (cd "$work" && "$OLDPWD/build-fuzz/tests/fuzz/$t" -max_total_time="$seconds" \
        -max_len=65536 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        "corpus/$t" > "$work/$t.log" 2>&1); then
    echo "fuzz: $t FAILED"; tail -n 40 "$work/$t.log"; failed=1
    mkdir -p build-fuzz/findings && cp "$work"/crash-* "$work"/timeout-* "$work"/oom-* \
      build-fuzz/findings/ 2>/dev/null || true
  else
    grep -E "stat::number_of_executed_units|cov:" "$work/$t.log" | tail -n 2 || true
  fi
done
exit $failed
