sift_add_test(test_cpu test_cpu.cpp LIBS sift_core LABELS unit)
