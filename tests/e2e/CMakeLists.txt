# End-to-end tests run the built `sift` binary (its path is a compile definition, and it is built first)
# and, for the report, headless Chromium where it is installed.
sift_add_test(test_report_browser test_report_browser.cpp LIBS sift_io nlohmann_json::nlohmann_json LABELS browser)
target_include_directories(test_report_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../report)
target_compile_definitions(test_report_browser PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>"
                                                      SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_report_browser sift)
sift_add_test(test_simulate test_simulate.cpp LIBS sift_io nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(test_simulate PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_simulate sift)
sift_add_test(test_long_runs test_long_runs.cpp LIBS nlohmann_json::nlohmann_json LABELS long)
target_compile_definitions(test_long_runs PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>" SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_long_runs sift)
sift_add_test(test_study test_study.cpp LIBS nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(test_study PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_study sift)
sift_add_test(test_explore test_explore.cpp LIBS nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(test_explore PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_explore sift)
# (test_optimize is the library's, tests/calibration; this one runs the command line.)
sift_add_test(test_optimize_cli test_optimize.cpp LIBS sift_io nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(test_optimize_cli PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_optimize_cli sift)
if(SIFT_MPI)
  # The study over MPI ranks (label mpi: scripts/test.sh runs it from a second, MPI build).
  sift_add_test(test_study_mpi test_study_mpi.cpp LIBS nlohmann_json::nlohmann_json LABELS mpi)
  target_compile_definitions(test_study_mpi PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>"
                                                    SIFT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_study_mpi sift)
  # The bench bed over MPI ranks (slab decomposition, docs/parallel.md).
  sift_add_test(test_bench_mpi test_bench_mpi.cpp LIBS nlohmann_json::nlohmann_json LABELS mpi)
  target_compile_definitions(test_bench_mpi PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>"
                                                    SIFT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_bench_mpi sift)
  # One screen over MPI ranks.
  sift_add_test(test_simulate_mpi test_simulate_mpi.cpp LIBS nlohmann_json::nlohmann_json LABELS mpi)
  target_compile_definitions(test_simulate_mpi PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>"
                                                       SIFT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_simulate_mpi sift)
endif()
