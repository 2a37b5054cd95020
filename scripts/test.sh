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
