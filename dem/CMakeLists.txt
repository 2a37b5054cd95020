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
  src/stop_rule.cpp
  src/slab_decomposition.cpp
  src/thread_pacer.cpp
)
target_include_directories(sift_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The screen writes run files; the passage probe reports attempt statistics.
target_link_libraries(sift_dem PUBLIC sift_core sift_io sift_stats)
# The contact kernel's square roots vectorise only when they need not set errno (nothing reads it);
# public, because the kernel is inline and vectorises wherever it is compiled (bench/, tests/).
target_compile_options(sift_dem PUBLIC -fno-math-errno)
# The kick-drift's floor() (the periodic wrap) vectorises only where it may not trap (nothing enables
# floating-point traps: no <cfenv> anywhere). On this one file: the results stay bit for bit those of
# before, while given to all of dem it let the compiler vectorise other loops with other roundings.
set_source_files_properties(src/engine.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
if(SIFT_OPENMP)
  target_link_libraries(sift_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
