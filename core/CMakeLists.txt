# The vocabulary of sift (docs/architecture.md): designs, feeds, materials, cases, events, run results, and
# the small computations on them. No third-party library: everything that only predicts links just this.
add_library(sift_core
  src/case_schema.cpp
  src/contact_time.cpp
  src/cpu.cpp
  src/explore.cpp
  src/goal.cpp
  src/paths.cpp
  src/screen_design.cpp
)
target_include_directories(sift_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(sift_core PUBLIC SIFT_VERSION="${PROJECT_VERSION}")
