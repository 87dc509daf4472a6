#!/usr/bin/env bash
# Installs the Debian packages navfuse needs (only those missing; apt-get as root, or sudo) and
# builds it into build/. Safe to run again: it installs nothing twice and rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libceres-dev libeigen3-dev libgeographiclib-dev libsuitesparse-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  libsqlite3-dev libmatio-dev liblz4-dev libbz2-dev libzstd-dev zlib1g-dev
  clang-format ccache
  # The Python module (python/), its tests and examples.
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib
  python3-dask python3-distributed python3-setuptools python3-wheel python3-venv
)
# Extra packages the tests use (browser check of the report, XML schema check, fuzzers).
if [ -f scripts/test-packages.txt ]; then
  while read -r p; do
    case "$p" in ""|\#*) ;; *) packages+=("$p") ;; esac
  done < scripts/test-packages.txt
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

start=$SECONDS
source scripts/ccache.sh
build_type="${NAVFUSE_BUILD_TYPE:-Release}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "${NAVFUSE_LAUNCHER[@]}" \
  > build.configure.log 2>&1 || {
  cat build.configure.log
  exit 1
}
rm -f build.configure.log
cmake --build build -j"$(nproc)"
echo "setup: built build/apps/navfuse ($((SECONDS - start)) s)"
