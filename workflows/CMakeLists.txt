# The workflows behind `sift study`, `sift explore` and `sift optimize` (docs/architecture.md): the runs they
# start as child `sift simulate` processes, the files they keep in their output folders, and the JSON of a
# run's statistics. A library rather than code in apps/sift, so that the command line and a Python binding
# call the same code; the command line only parses its flags, calls and prints.
add_library(sift_workflows
  src/child.cpp
  src/run_json.cpp
  src/study.cpp
  src/explore.cpp
  src/optimize.cpp
)
target_include_directories(sift_workflows PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sift_workflows
  PUBLIC sift_calibration sift_models sift_io sift_stats sift_core nlohmann_json::nlohmann_json
  PRIVATE sift_report)
