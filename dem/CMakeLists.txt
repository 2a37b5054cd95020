add_library(sift_dem
  src/attempt_tracker.cpp
  src/bench_case.cpp
  src/blow_up.cpp
  src/deck_pass.cpp
  src/engine.cpp
  src/impact.cpp
  src/neighbor_list.cpp
  src/pair_pass.cpp
  src/passage_probe.cpp
  src/perforated_deck.cpp
  src/screen_simulation.cpp
  src/slab_decomposition.cpp
  src/thread_pacer.cpp
)
target_include_directories(sift_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The screen writes run files; the passage probe reports attempt statistics.
target_link_libraries(sift_dem PUBLIC sift_core sift_io sift_stats)
# The contact kernel's square roots vectorise only when they need not set errno (nothing reads it);
# public, because the kernel is inline and vectorises wherever it is compiled (bench/, tests/).
target_compile_options(sift_dem PUBLIC -fno-math-errno)
if(SIFT_OPENMP)
  target_link_libraries(sift_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
