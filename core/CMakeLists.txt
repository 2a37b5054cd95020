add_library(sift_core
  src/attempt_stats.cpp
  src/case.cpp
  src/case_schema.cpp
  src/contact_time.cpp
  src/cpu.cpp
  src/measured_csv.cpp
  src/run_file.cpp
  src/screen_design.cpp
  src/study.cpp
  src/goal.cpp
  src/explore.cpp
)
target_include_directories(sift_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sift_core PRIVATE tomlplusplus::tomlplusplus)
# Run files (HDF5) and the chi-square tail of the attempt statistics (GSL).
target_link_libraries(sift_core PRIVATE hdf5::hdf5 GSL::gsl)
target_compile_definitions(sift_core PUBLIC SIFT_VERSION="${PROJECT_VERSION}")
