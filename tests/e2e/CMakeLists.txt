# End-to-end tests run the built `sift` binary (its path is a compile definition, and it is built first)
# and, for the report, headless Chromium where it is installed.
sift_add_test(test_report_browser test_report_browser.cpp LIBS sift_core nlohmann_json::nlohmann_json LABELS browser)
target_include_directories(test_report_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../report)
target_compile_definitions(test_report_browser PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_report_browser sift)
sift_add_test(test_simulate test_simulate.cpp LIBS sift_core nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(test_simulate PRIVATE SIFT_BINARY="$<TARGET_FILE:sift>")
add_dependencies(test_simulate sift)
