sift_add_test(test_case_loader test_case_loader.cpp LIBS sift_core LABELS unit)
