sift_add_test(test_least_squares test_least_squares.cpp LIBS sift_calibration LABELS unit)
sift_add_test(test_fit_recovery test_fit_recovery.cpp LIBS sift_calibration LABELS unit)
sift_add_test(test_fit_cli test_fit_cli.cpp LIBS sift_calibration LABELS unit)
# The CLI tests run the built binary: its path is a compile definition, and it must be built first.
target_compile_definitions(test_fit_cli PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_fit_cli sift)
# Predictions on data/cases written as CSV, read back and fitted (every model), and `sift predict --csv`.
sift_add_test(test_csv_round_trip test_csv_round_trip.cpp LIBS sift_calibration sift_io LABELS unit)
target_compile_definitions(test_csv_round_trip PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>"
                                                       SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_csv_round_trip sift)
sift_add_test(test_bands test_bands.cpp LIBS sift_calibration LABELS unit)
sift_add_test(test_multifidelity test_multifidelity.cpp LIBS sift_calibration LABELS unit)
# Screen design by optimisation: goals on a model fitted to a synthetic series (calibration/optimize.hpp).
sift_add_test(test_optimize test_optimize.cpp LIBS sift_calibration sift_io LABELS unit)
# FIT.json and passage-probe JSON inputs that the fuzzers found mishandled (docs/testing.md, "Fuzzing").
sift_add_test(test_json_inputs test_json_inputs.cpp LIBS sift_calibration LABELS unit)
# Parameters the data do not determine: the flags of sift fit, the fit file and the report.
sift_add_test(test_determination test_determination.cpp LIBS sift_calibration LABELS unit)
# Fit files record their sources relative to themselves (relocatable fits, no machine paths).
sift_add_test(test_fit_sources test_fit_sources.cpp LIBS sift_calibration LABELS unit)
target_compile_definitions(test_fit_sources PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The domain of a fit and where predictions lie against it (inside, outside, not represented).
sift_add_test(test_domain test_domain.cpp LIBS sift_calibration LABELS unit)
# Model discrepancy: total bands (parameter + discrepancy from leave-one-design-out) cover a wrong model.
sift_add_test(test_discrepancy test_discrepancy.cpp LIBS sift_calibration LABELS unit)
# Joint calibration on passings, p per attempt and attempts per metre: interval coverage on synthetic data.
# Label `heavy`: in the default suite, not in the sanitizer builds (fits of thirteen parameters, about a
# minute in Release and many under ASan). Its tests were labelled `long` by accident until 2026-12-25:
# the coverage executable below registered the same test names, and ctest gave the names its label.
sift_add_test(test_joint_calibration test_joint_calibration.cpp LIBS sift_calibration sift_io LABELS heavy)
target_compile_definitions(test_joint_calibration PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The same with the 30-set coverage test (minutes): opt-in.
sift_add_test(test_joint_coverage test_joint_calibration.cpp LIBS sift_calibration sift_io LABELS long)
target_compile_definitions(test_joint_coverage PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SIFT_JOINT_COVERAGE=1)
# The response surface's parameter intervals against a known truth over operating designs (~25 s).
sift_add_test(test_response_surface_coverage test_response_surface_coverage.cpp LIBS sift_calibration LABELS heavy)
