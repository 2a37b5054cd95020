add_library(sift_core
  src/case.cpp
  src/contact_time.cpp
  src/screen_design.cpp
)
target_include_directories(sift_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sift_core PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(sift_core PUBLIC SIFT_VERSION="${PROJECT_VERSION}")
