# Timings live here, not in the tests: `cmake --build BUILD --target bench`
# builds and runs them (Google Benchmark; medians of repeated runs).
find_package(benchmark REQUIRED)

add_executable(proca_bench descriptor_bench.cc place_index_bench.cc)
target_link_libraries(proca_bench PRIVATE proca_retrieval faiss OpenMP::OpenMP_CXX benchmark::benchmark)

# The index at a million entries and on disk, one type per process
# (scripts/bench-index-scale.sh); not part of `bench`, which stays short.
add_executable(proca_index_scale index_scale.cc)
target_link_libraries(proca_index_scale PRIVATE proca_retrieval faiss)

add_custom_target(bench
  COMMAND proca_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
  DEPENDS proca_bench
  USES_TERMINAL
  COMMENT "Running proca's benchmarks")
# The descriptor benchmark reads the private dense-SIFT header.
target_include_directories(proca_bench PRIVATE ${PROJECT_SOURCE_DIR})
