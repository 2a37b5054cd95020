sift_add_test(test_cpu test_cpu.cpp LIBS sift_core LABELS unit)
# The case schema (core) against the loader (io) and the user guide's key tables (docs/user-guide.md).
sift_add_test(test_case_schema test_case_schema.cpp LIBS sift_core sift_io LABELS unit)
target_compile_definitions(test_case_schema PRIVATE SIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
