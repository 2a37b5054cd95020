#!/usr/bin/env bash
# The whole test command: install dependencies, configure, build, run the test suite.
# Exits non-zero on any failure. Opt-in long physics tests: SIFT_TEST_LABELS=long scripts/test.sh
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
SIFT_WITH_CHROMIUM=${SIFT_WITH_CHROMIUM:-1} scripts/setup.sh
build=${SIFT_BUILD_DIR:-build}
jobs=${SIFT_JOBS:-$(nproc)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
cd "$build"
if [[ -n "${SIFT_TEST_LABELS:-}" ]]; then
  ctest --output-on-failure -j "$jobs" -L "$SIFT_TEST_LABELS"
else
  # The default suite: everything except tests labelled `long` (opt-in physics runs).
  ctest --output-on-failure -j "$jobs" -LE long
fi
cd "$here"
# The MPI build (SIFT_MPI=ON) and its tests under mpirun: a second build folder, only what they need.
# SIFT_WITH_MPI_TESTS=0 skips it.
if [[ "${SIFT_WITH_MPI_TESTS:-1}" == "1" ]]; then
  mpi_build=${SIFT_MPI_BUILD_DIR:-build-mpi}
  cmake -S . -B "$mpi_build" -DCMAKE_BUILD_TYPE=Release -DSIFT_MPI=ON -DSIFT_BUILD_BENCH=OFF
  cmake --build "$mpi_build" -j "$jobs" --target sift test_study_mpi
  (cd "$mpi_build" && ctest --output-on-failure -L mpi)
fi
