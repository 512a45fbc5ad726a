# Google Benchmark programs: not tests, never run by ctest. See tests/bench/RESULTS.md.
find_package(benchmark REQUIRED)
add_executable(couette_bench couette_bench.cpp)
target_link_libraries(couette_bench PRIVATE couette_sim benchmark::benchmark)
