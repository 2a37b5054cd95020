sift_add_test(test_case_loader test_case_loader.cpp LIBS sift_io LABELS unit)
target_compile_definitions(test_case_loader PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The run-file test also opens the file with the HDF5 C API to compare datasets byte for byte.
sift_add_test(test_run_file test_run_file.cpp LIBS sift_io hdf5::hdf5 LABELS unit)
sift_add_test(test_measured_csv test_measured_csv.cpp LIBS sift_io LABELS unit)
# What the fuzzers found in the case, CSV and run-file readers (docs/testing.md, "Fuzzing"); it edits a run
# file's values with the HDF5 C API.
sift_add_test(test_input_hardening test_input_hardening.cpp LIBS sift_io sift_stats hdf5::hdf5 LABELS unit)
