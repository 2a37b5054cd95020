sift_add_test(test_case_loader test_case_loader.cpp LIBS sift_core LABELS unit)
target_compile_definitions(test_case_loader PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sift_add_test(test_attempt_stats test_attempt_stats.cpp LIBS sift_core LABELS unit)
# The run-file test also opens the file with the HDF5 C API to compare datasets byte for byte.
sift_add_test(test_run_file test_run_file.cpp LIBS sift_core hdf5::hdf5 LABELS unit)
sift_add_test(test_censoring test_censoring.cpp LIBS sift_core LABELS unit)
sift_add_test(test_cpu test_cpu.cpp LIBS sift_core LABELS unit)
# What the fuzzers found in the case, CSV and run-file readers (docs/testing.md, "Fuzzing"); it edits a run
# file's values with the HDF5 C API.
sift_add_test(test_input_hardening test_input_hardening.cpp LIBS sift_core hdf5::hdf5 LABELS unit)
# The case schema against the loader and the user guide's key tables (docs/user-guide.md).
sift_add_test(test_case_schema test_case_schema.cpp LIBS sift_core LABELS unit)
target_compile_definitions(test_case_schema PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
