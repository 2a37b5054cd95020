# Google Benchmark micro-benchmarks (not part of ctest). The throughput case is `sift bench`.
