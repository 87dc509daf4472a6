#!/usr/bin/env bash
# Whether two navfuse programs read recordings alike: `info`, `info --json` and `import` (the
# drive log written, byte for byte) of every folder and file of ../shared/datasets, the default
# dataset and freecode23's two CSVs, with their exit status and messages.
#   scripts/check_reads_identical.sh BEFORE_NAVFUSE [AFTER_NAVFUSE]
# AFTER defaults to build/apps/navfuse. Prints one line per input that differs and exits 1 if
# any does; the outputs are left in a temporary folder named at the end.
set -uo pipefail
cd "$(dirname "$0")/.."
before=$(realpath "${1:?usage: $0 BEFORE_NAVFUSE [AFTER_NAVFUSE]}")
after=$(realpath "${2:-build/apps/navfuse}")
data=../shared/datasets
out=$(mktemp -d /tmp/navfuse_reads.XXXXXX)

inputs=(datasets/default/drive.log "$data/nu-s24-freecode23/first_test/town_imu.csv
$data/nu-s24-freecode23/first_test/town_gps.csv")
if [ -d "$data" ]; then
  while IFS= read -r p; do inputs+=("$p"); done < <(find "$data" -mindepth 1 -maxdepth 3 \
    \( -type d -o -type f \) ! -name '*.md' ! -path '*/metadata.yaml' ! -name '*_0.db3' \
    ! -name '*_0.mcap' | sort)
else
  echo "$data not found: checking the default dataset only"
  inputs=(datasets/default/drive.log)
fi

# Runs one program on one input (a newline-separated list of paths) into $out/NAME/WHICH.
run() {
  local bin=$1 dir=$2 args
  mapfile -t args <<< "$3"
  mkdir -p "$dir"
  "$bin" info "${args[@]}" > "$dir/info.txt" 2>&1
  echo "exit $?" >> "$dir/info.txt"
  "$bin" info --json "${args[@]}" > "$dir/info.json" 2>&1
  echo "exit $?" >> "$dir/info.json"
  "$bin" import "${args[@]}" -o "$dir/import.log" 2>&1 | sed "s|$dir/||g" > "$dir/import.txt"
  echo "exit ${PIPESTATUS[0]}" >> "$dir/import.txt"
}

differ=0
n=0
for input in "${inputs[@]}"; do
  n=$((n + 1))
  run "$before" "$out/$n/before" "$input"
  run "$after" "$out/$n/after" "$input"
  if ! diff -r -q "$out/$n/before" "$out/$n/after" > /dev/null; then
    echo "differs: ${input//$'\n'/ } ($out/$n)"
    differ=1
  fi
done
echo "$n inputs compared; outputs in $out"
exit $differ
