sift_add_test(test_report_data test_report_data.cpp LIBS sift_report sift_io LABELS unit)
sift_add_test(test_report_html test_report_html.cpp LIBS sift_report sift_io LABELS unit)
