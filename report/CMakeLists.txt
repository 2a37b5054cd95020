add_library(sift_report
  src/data.cpp
  src/figures.cpp
  src/gnuplot.cpp
  src/html.cpp
  src/report.cpp
)
target_include_directories(sift_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Reads run files through io and fit files through calibration; never the DEM.
target_link_libraries(sift_report PUBLIC sift_calibration sift_models sift_io sift_stats sift_core
                                         nlohmann_json::nlohmann_json)
