# Google Benchmark micro-benchmarks (not part of ctest). The throughput case is `sift bench`.
add_executable(bench_deck bench_deck.cpp)
target_link_libraries(bench_deck PRIVATE sift_dem benchmark::benchmark_main)
add_executable(bench_models bench_models.cpp)
target_link_libraries(bench_models PRIVATE sift_calibration sift_models benchmark::benchmark_main)
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE sift_dem benchmark::benchmark_main)
# The contact batch is private to the engine (dem/src/); its micro-benchmark reads it from there.
target_include_directories(bench_engine PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
