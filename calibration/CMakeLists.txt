add_library(sift_calibration
  src/data_set.cpp
  src/run_input.cpp
  src/least_squares.cpp
  src/fit.cpp
  src/efficiency_curve.cpp
  src/fit_file.cpp
  src/bands.cpp
  src/optimize.cpp
  src/determination.cpp
  src/domain.cpp
  src/discrepancy.cpp
)
target_include_directories(sift_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sift_calibration
  PUBLIC sift_models sift_io sift_core nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::NLOPT GSL::gsl Eigen3::Eigen)
# GCC 12's AVX-512 intrinsics headers trip -Wmaybe-uninitialized inside Eigen's packet code under
# -march=native (a false positive in the compiler's own header, not in this code).
set_source_files_properties(src/least_squares.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
