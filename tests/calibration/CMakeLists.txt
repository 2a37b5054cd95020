sift_add_test(test_measured_csv test_measured_csv.cpp LIBS sift_core LABELS unit)
sift_add_test(test_least_squares test_least_squares.cpp LIBS sift_calibration LABELS unit)
sift_add_test(test_fit_recovery test_fit_recovery.cpp LIBS sift_calibration LABELS unit)
sift_add_test(test_fit_cli test_fit_cli.cpp LIBS sift_calibration LABELS unit)
# The CLI tests run the built binary: its path is a compile definition, and it must be built first.
target_compile_definitions(test_fit_cli PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_fit_cli sift)
