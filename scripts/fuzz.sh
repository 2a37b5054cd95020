#!/usr/bin/env bash
# Coverage-guided fuzzing of the input parsers (docs/testing.md, "Fuzzing"): configures and builds the
# libFuzzer harnesses of fuzz/ with clang in their own build folder (CMake option SIFT_FUZZ; only core,
# stats, io, process_models and calibration, instrumented), then runs each harness for a fixed time from its
# seed corpus fuzz/corpus/<harness>/. Exits 1 when any harness finds a crash, a sanitizer report, a hang,
# an out-of-memory or a broken invariant; the input that did it is kept in <build>/fuzz-findings/<harness>/
# (reproduce: <build>/fuzz/<harness> <that file>). New corpus entries go to <build>/fuzz-corpus/<harness>/,
# never into the source tree, and later runs start from them too.
#
# Usage: scripts/fuzz.sh [harness...]        (default: every harness)
# Environment: SIFT_FUZZ_SECONDS   seconds per harness (default 30)
#              SIFT_FUZZ_BUILD_DIR build folder (default build-fuzz)
#              SIFT_JOBS           build parallelism (default: the number of cores)
#              SIFT_FUZZ_SEED      libFuzzer's -seed (default: none, a new random sequence each run; the
#                                  test command's smoke run fixes it, so that a run of the same code
#                                  retraces the same inputs)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
build=${SIFT_FUZZ_BUILD_DIR:-build-fuzz}
seconds=${SIFT_FUZZ_SECONDS:-30}
jobs=${SIFT_JOBS:-$(nproc)}
all=(fuzz_case fuzz_measured_csv fuzz_fit_json fuzz_study fuzz_goal fuzz_space fuzz_run_file)
harnesses=("$@")
((${#harnesses[@]})) || harnesses=("${all[@]}")

if ! command -v clang++ > /dev/null; then
  echo "fuzz: clang++ not found: run scripts/setup.sh (it installs clang and libclang-rt-14-dev)" >&2
  exit 2
fi
# A folder configured with another compiler keeps it: say so rather than build with the wrong one.
if [[ -f "$build/CMakeCache.txt" ]] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang' "$build/CMakeCache.txt"; then
  echo "fuzz: $build was configured with another C++ compiler; remove it or set SIFT_FUZZ_BUILD_DIR" >&2
  exit 2
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -DSIFT_FUZZ=ON -DSIFT_BUILD_TESTS=OFF -DSIFT_BUILD_BENCH=OFF \
  -DSIFT_OPENMP=OFF -DSIFT_MPI=OFF -DSIFT_NATIVE=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" > /dev/null
cmake --build "$build" -j "$jobs" --target "${harnesses[@]}"

build=$(cd "$build" && pwd)
failed=()
for h in "${harnesses[@]}"; do
  findings="$build/fuzz-findings/$h"
  corpus="$build/fuzz-corpus/$h"
  scratch="$build/fuzz-tmp/$h"
  log="$build/fuzz-logs/$h.log"
  mkdir -p "$findings" "$corpus" "$scratch" "$(dirname "$log")"
  before=$(find "$findings" -type f | wc -l)
  echo "fuzz: $h for ${seconds} s"
  rc=0
  # The harness's scratch files (its folder of cases, the run file it edits) live under TMPDIR.
  # A space file of a 96 x 96 grid loads 9,216 rewritten cases (each checked by loading it): 22 s under the
  # fuzz build's instrumentation (measured). Slow, not hung: that harness gets 40 s an input.
  timeout=2
  [[ $h == fuzz_space ]] && timeout=40
  seed_flag=()
  [[ -n "${SIFT_FUZZ_SEED:-}" ]] && seed_flag=(-seed="$SIFT_FUZZ_SEED")
  TMPDIR="$scratch" "$build/fuzz/$h" "${seed_flag[@]}" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" "fuzz/corpus/$h" > "$log" 2>&1 || rc=$?
  after=$(find "$findings" -type f | wc -l)
  # libFuzzer's last status line: "#N DONE cov: C ft: F corp: ... exec/s: E rss: R".
  status=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  echo "fuzz: $h: ${status:-no status line}"
  if ((rc != 0 || after > before)); then
    echo "fuzz: $h FAILED (exit status $rc); input kept in $findings, log $log:" >&2
    grep -E 'contract broken|ERROR: |SUMMARY: |runtime error|Test unit written' "$log" | head -n 8 >&2 || true
    failed+=("$h")
  fi
done
rm -rf "$build/fuzz-tmp"
if ((${#failed[@]})); then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: ${#harnesses[@]} harnesses ran ${seconds} s each without a finding"
