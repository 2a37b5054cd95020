add_library(sift_models
  src/probability.cpp
  src/attempts.cpp
  src/conveying.cpp
  src/conveyed_screen.cpp
  src/lanes.cpp
  src/screen_models.cpp
  src/partition.cpp
  src/response_surface.cpp
  src/registry.cpp
)
target_include_directories(sift_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sift_models PUBLIC sift_core)
