#!/usr/bin/env bash
# Installs every Debian package that sift's build, tests and demo need.
# Idempotent: only packages that are missing are installed.
# Set SIFT_WITH_CHROMIUM=1 to also install the headless browser used by the report test.
# Set SIFT_WITH_PEERS=1 to also install the LIGGGHTS peer (Debian's liggghts 3.8: /usr/bin/liggghts) that
# scripts/liggghts_screen.py and bench/liggghts/time_screen.sh run against sift (docs/performance.md), and
# GNU time (/usr/bin/time -v), with which the timing driver reads each run's peak memory.
# clang-format: the format check (scripts/check_format.sh). clang, its sanitizer run times
# (libclang-rt-dev: not pulled in without recommends) and LLVM's OpenMP with Archer (libomp-dev): the
# ThreadSanitizer build (docs/testing.md). pybind11 and the python3 packages: the Python package
# (python/, docs/python.md) and its tests; pandas and matplotlib for the DataFrames and the examples.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libgsl-dev libnlopt-cxx-dev libnlopt-dev libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  gnuplot-nox
  libopenmpi-dev openmpi-bin
  clang-format
  clang libclang-rt-dev libomp-dev
  pybind11-dev python3-dev python3-numpy python3-pandas python3-pytest python3-matplotlib
)
if [[ "${SIFT_WITH_CHROMIUM:-0}" == "1" ]]; then
  packages+=(chromium)
fi
if [[ "${SIFT_WITH_PEERS:-0}" == "1" ]]; then
  packages+=(liggghts time)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
