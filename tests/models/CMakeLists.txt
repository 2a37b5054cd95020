sift_add_test(test_probability test_probability.cpp LIBS sift_models LABELS unit)
sift_add_test(test_screen_models test_screen_models.cpp LIBS sift_models LABELS unit)
sift_add_test(test_partition test_partition.cpp LIBS sift_models LABELS unit)
