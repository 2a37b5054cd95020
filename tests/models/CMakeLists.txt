sift_add_test(test_probability test_probability.cpp LIBS sift_models LABELS unit)
sift_add_test(test_screen_models test_screen_models.cpp LIBS sift_models LABELS unit)
sift_add_test(test_partition test_partition.cpp LIBS sift_models LABELS unit)
sift_add_test(test_lanes test_lanes.cpp LIBS sift_models LABELS unit)
# Noise-free synthetic passings from the lane and frailty models: the fit recovers the parameters.
sift_add_test(test_lane_recovery test_lane_recovery.cpp LIBS sift_calibration LABELS unit)
target_include_directories(test_lane_recovery PRIVATE ${PROJECT_SOURCE_DIR}/tests/calibration)
sift_add_test(test_conveying test_conveying.cpp LIBS sift_models LABELS unit)
sift_add_test(test_response_surface test_response_surface.cpp LIBS sift_models LABELS unit)
