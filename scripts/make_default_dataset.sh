#!/bin/sh
# Regenerates datasets/default/ (the project's default drive, issue 3) with `navfuse simulate`.
# Usage: scripts/make_default_dataset.sh [path/to/navfuse]   (default: build/apps/navfuse)
# The output is byte-identical for the same navfuse version (seeded; our own distributions).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
navfuse=${1:-"$here/build/apps/navfuse"}
out="$here/datasets/default"
mkdir -p "$out"
"$navfuse" simulate --seed 1 --duration 600 --truth-rate 5 \
  -o "$out/drive.log" --truth "$out/truth.json"
ls -l "$out"
