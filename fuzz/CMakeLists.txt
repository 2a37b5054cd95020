# libFuzzer harnesses of the input parsers (docs/testing.md, "Fuzzing"; scripts/fuzz.sh runs them).
# Configure with clang: CC=clang CXX=clang++ cmake -S . -B build-fuzz -DSIFT_FUZZ=ON
#   -DSIFT_BUILD_TESTS=OFF -DSIFT_BUILD_BENCH=OFF -DSIFT_OPENMP=OFF, then build the target sift_fuzz (only
# the harnesses and the libraries they link: core, io, stats, process_models, calibration; not dem or apps).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SIFT_FUZZ=ON needs clang (libFuzzer), and the C++ compiler is ${CMAKE_CXX_COMPILER_ID}: "
                      "configure a separate build folder with CC=clang CXX=clang++ cmake -S . -B build-fuzz "
                      "-DSIFT_FUZZ=ON -DSIFT_BUILD_TESTS=OFF -DSIFT_BUILD_BENCH=OFF -DSIFT_OPENMP=OFF "
                      "(or run scripts/fuzz.sh, which does)")
endif()

set(SIFT_FUZZ_SANITIZERS address,undefined)
# The libraries the harnesses reach: coverage instrumentation without libFuzzer's main, and the sanitizers.
# Their link interface carries the sanitizer runtimes, so that anything else in this tree that links them
# still links.
foreach(lib sift_core sift_stats sift_io sift_models sift_calibration)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,${SIFT_FUZZ_SANITIZERS}
                                        -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(${lib} INTERFACE -fsanitize=${SIFT_FUZZ_SANITIZERS})
endforeach()

add_library(sift_fuzz_toml OBJECT toml_instrumented.cpp)
target_link_libraries(sift_fuzz_toml PRIVATE tomlplusplus::tomlplusplus)

add_custom_target(sift_fuzz)
# sift_add_fuzzer(NAME LIBS...): fuzz/NAME.cpp, one executable, corpus in fuzz/corpus/NAME/.
function(sift_add_fuzzer name)
  add_executable(${name} ${name}.cpp $<TARGET_OBJECTS:sift_fuzz_toml>)
  target_link_libraries(${name} PRIVATE ${ARGN} tomlplusplus::tomlplusplus)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${SIFT_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                                         -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${SIFT_FUZZ_SANITIZERS})
  add_dependencies(sift_fuzz ${name})
endfunction()

foreach(f sift_fuzz_toml)
  target_compile_options(${f} PRIVATE -fsanitize=fuzzer-no-link,${SIFT_FUZZ_SANITIZERS}
                                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
endforeach()

sift_add_fuzzer(fuzz_case sift_io)
sift_add_fuzzer(fuzz_measured_csv sift_io)
sift_add_fuzzer(fuzz_fit_json sift_calibration)
sift_add_fuzzer(fuzz_study sift_io)
sift_add_fuzzer(fuzz_goal sift_io)
sift_add_fuzzer(fuzz_space sift_io)
# The run-file harness edits the template with the HDF5 C API.
sift_add_fuzzer(fuzz_run_file sift_io hdf5::hdf5)
