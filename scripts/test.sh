#!/usr/bin/env bash
# The whole test command: install dependencies, configure, build (warnings are errors), run the test suite,
# then the checks of docs/testing.md: the MPI build, the clang-format check, an AddressSanitizer +
# UndefinedBehaviorSanitizer build, a ThreadSanitizer build (SIFT_WITH_SANITIZERS=0 leaves both out) and a
# short run of every fuzz harness (SIFT_WITH_FUZZ=0 leaves it out).
# Exits non-zero on any failure.
# Opt-in long physics tests: SIFT_TEST_LABELS=long scripts/test.sh
# Checks can be turned off: SIFT_WITH_PYTHON_TESTS=0, SIFT_WITH_MPI_TESTS=0, SIFT_WITH_FORMAT_CHECK=0;
# SIFT_WITH_ASAN=0 or SIFT_WITH_TSAN=0 leaves out one sanitizer build; SIFT_CI_FUZZ_SECONDS (default 20) is each fuzz harness's time.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
SIFT_WITH_CHROMIUM=${SIFT_WITH_CHROMIUM:-1} scripts/setup.sh
build=${SIFT_BUILD_DIR:-build}
jobs=${SIFT_JOBS:-$(nproc)}
stage_start=$SECONDS
stage_done() { echo "test.sh: $1 took $((SECONDS - stage_start)) s"; stage_start=$SECONDS; }

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSIFT_WERROR=ON
cmake --build "$build" -j "$jobs"
cd "$build"
if [[ -n "${SIFT_TEST_LABELS:-}" ]]; then
  ctest --output-on-failure -j "$jobs" -L "$SIFT_TEST_LABELS"
else
  # The default suite: everything except tests labelled `long` (opt-in physics runs).
  ctest --output-on-failure -j "$jobs" -LE long
fi
cd "$here"
stage_done "main build and tests"

# The Python package (python/, docs/python.md): its pytest suite against the extension the main build made
# (build/python), comparing with the `sift` of the same build. Skipped when the build has no Python
# package (SIFT_PYTHON=OFF: no pybind11). SIFT_WITH_PYTHON_TESTS=0 skips it.
if [[ "${SIFT_WITH_PYTHON_TESTS:-1}" == "1" ]]; then
  build_abs=$(cd "$build" && pwd)
  if grep -q '^SIFT_PYTHON:BOOL=ON' "$build_abs/CMakeCache.txt"; then
    python=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build_abs/CMakeCache.txt")
    # No bytecode or pytest cache in the source tree.
    PYTHONPATH="$build_abs/python" PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg \
      "$python" -m pytest -q -p no:cacheprovider python/tests
  else
    echo "test.sh: the build has no Python package (SIFT_PYTHON=OFF): Python tests skipped"
  fi
  stage_done "Python package tests"
fi

# The MPI build (SIFT_MPI=ON) and its tests under mpirun: a second build folder, only what they need.
# SIFT_WITH_MPI_TESTS=0 skips it.
if [[ "${SIFT_WITH_MPI_TESTS:-1}" == "1" ]]; then
  mpi_build=${SIFT_MPI_BUILD_DIR:-build-mpi}
  cmake -S . -B "$mpi_build" -DCMAKE_BUILD_TYPE=Release -DSIFT_MPI=ON -DSIFT_BUILD_BENCH=OFF
  cmake --build "$mpi_build" -j "$jobs" --target sift test_study_mpi test_bench_mpi test_simulate_mpi
  (cd "$mpi_build" && ctest --output-on-failure -L mpi)
  stage_done "MPI build and tests"
fi

# Every tracked C++ file formatted as .clang-format says. SIFT_WITH_FORMAT_CHECK=0 skips it.
if [[ "${SIFT_WITH_FORMAT_CHECK:-1}" == "1" ]]; then
  if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    scripts/check_format.sh
  else
    echo "test.sh: not a git checkout, so no list of tracked files: format check skipped"
  fi
  stage_done "format check"
fi

# The sanitizer builds (docs/testing.md). No -Werror there: GCC's warnings at -O1 with instrumentation
# include false ones (-Wmaybe-uninitialized inside std::regex), and the main build already has it.
# Sanitizers stop the process at the first finding (-fno-sanitize-recover=all), so a finding fails its test.
sanitizers=${SIFT_WITH_SANITIZERS:-1}

# AddressSanitizer + UndefinedBehaviorSanitizer (and LeakSanitizer, part of ASan): the unit and e2e tests (not
# the `heavy` fits, minutes each under ASan);
# the e2e tests run the instrumented `sift`. SIFT_WITH_ASAN=0 skips it.
if [[ "${SIFT_WITH_ASAN:-$sanitizers}" == "1" ]]; then
  asan_build=${SIFT_ASAN_BUILD_DIR:-build-asan}
  cmake -S . -B "$asan_build" -DCMAKE_BUILD_TYPE=Debug -DSIFT_SANITIZE=address,undefined \
    -DSIFT_BUILD_BENCH=OFF -DSIFT_NATIVE=OFF
  cmake --build "$asan_build" -j "$jobs"
  (cd "$asan_build" &&
    UBSAN_OPTIONS="print_stacktrace=1 ${UBSAN_OPTIONS:-}" \
      ctest --output-on-failure -j "$jobs" -L 'unit|e2e' -LE 'long|browser|mpi')
  stage_done "ASan+UBSan build and tests"
fi

# ThreadSanitizer: the tests that run the engine on two or more threads (tests/dem), and the e2e tests of
# `sift simulate --threads 2` (the screen simulation's own parallel region). Built with clang
# and LLVM's OpenMP, whose Archer tool tells TSan about OpenMP's synchronisation (GCC's libgomp is not
# instrumented: false reports on its barriers); the top-level CMakeLists.txt finds libarcher, and the tests
# load it through OMP_TOOL_LIBRARIES. ignore_noninstrumented_modules=1: what Archer asks for, so that
# TSan does not check the memory accesses inside libomp itself (docs/testing.md). SIFT_WITH_TSAN=0 skips it.
if [[ "${SIFT_WITH_TSAN:-$sanitizers}" == "1" ]]; then
  tsan_build=${SIFT_TSAN_BUILD_DIR:-build-tsan}
  cmake -S . -B "$tsan_build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DSIFT_SANITIZE=thread -DSIFT_BUILD_BENCH=OFF -DSIFT_NATIVE=OFF
  # The threaded tests: their executables, and their suites for ctest (these executables hold no others).
  cmake --build "$tsan_build" -j "$jobs" --target test_engine_physics test_neighbor_list test_passage_probe \
    test_simulate test_screen_decomposed
  archer=$(sed -n 's/^SIFT_ARCHER_LIBRARY:[A-Z]*=//p' "$tsan_build/CMakeCache.txt")
  (cd "$tsan_build" &&
    OMP_TOOL_LIBRARIES=$archer TSAN_OPTIONS="ignore_noninstrumented_modules=1 ${TSAN_OPTIONS:-}" \
      ctest --output-on-failure -j "$jobs" -R '^(EnginePhysics|NeighborList|PassageProbe|Simulate|ScreenDecomposed)\.')
  stage_done "TSan build and threaded tests"
fi

# Fuzzing (docs/testing.md, "Fuzzing"): every libFuzzer harness for a short fixed time from its committed
# seed corpus. A finding (crash, sanitizer report, hang, broken contract) fails the stage; scripts/fuzz.sh
# keeps the input in build-fuzz/fuzz-findings/. 20 s each is a smoke run that catches a parser change
# breaking the contract near the seeds; long campaigns are run by hand (scripts/fuzz.sh, default 30 s).
# A fixed libFuzzer seed: the same code retraces the same inputs, so the stage fails for a change in the
# code, not for a lucky draw (the hand-run campaigns draw new ones).
if [[ "${SIFT_WITH_FUZZ:-1}" == "1" ]]; then
  SIFT_FUZZ_SEED=${SIFT_FUZZ_SEED:-1} SIFT_FUZZ_SECONDS=${SIFT_CI_FUZZ_SECONDS:-20} SIFT_JOBS=$jobs \
    scripts/fuzz.sh
  stage_done "fuzz harnesses"
fi
