# Benchmarks, not tests: built, never run by ctest. See tests/bench/RESULTS.md.
find_package(benchmark REQUIRED)
add_executable(couette_bench couette_bench.cpp)
target_link_libraries(couette_bench PRIVATE couette_sim benchmark::benchmark)
# BM_TeamSync times OpenMP's fork, join and barriers themselves (none under ThreadSanitizer).
if(NOT COUETTE_TSAN)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(couette_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
if(COUETTE_BUILD_RENDER)
  add_executable(couette_bench_render bench_render.cpp)
  target_link_libraries(couette_bench_render PRIVATE couette_render benchmark::benchmark)
  target_include_directories(couette_bench_render PRIVATE ${COUETTE_INCLUDE_ROOTS}/tests)
endif()
# Contact census of a sheared checkpoint (docs/fidelity.md): a measuring tool, built on demand.
add_executable(contact_census EXCLUDE_FROM_ALL contact_census.cpp)
target_link_libraries(contact_census PRIVATE couette_sim)
# Where the preparation's time goes (issue 7): phases, steps, checks over time. Built on demand.
add_executable(prepare_trace EXCLUDE_FROM_ALL prepare_trace.cpp)
target_link_libraries(prepare_trace PRIVATE couette_sim)
# BM_Cell reads the shipped scenes.
target_compile_definitions(couette_bench PRIVATE COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
