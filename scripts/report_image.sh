#!/usr/bin/env bash
# Makes docs/report.png, the README's picture of the report, from a real report.html:
#   scripts/report_image.sh [REPORT.html]   (default: out/default/report.html of the main job)
# Headless Chromium (Debian's chromium) renders the page; the screenshot is the top of it.
set -euo pipefail
cd "$(dirname "$0")/.."
report="$(realpath "${1:-out/default/report.html}")"
[ -f "$report" ] || { echo "report_image.sh: $report: no such report (run the main job first)" >&2; exit 1; }
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
mkdir -p docs
timeout 60 chromium --headless --no-sandbox --disable-gpu --no-first-run --hide-scrollbars \
  --disable-background-networking --disable-component-update --disable-sync \
  --disable-dev-shm-usage --user-data-dir="$profile" --window-size=1400,1500 \
  --screenshot="$PWD/docs/report.png" "file://$report" 2> "$profile/chromium.log" ||
  { cat "$profile/chromium.log" >&2; exit 1; }
echo "wrote docs/report.png from $report"
