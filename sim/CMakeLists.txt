# The simulation core: no GL, GLFW or ImGui here.
add_library(couette_sim STATIC
  contact_law.cpp
  neighbours.cpp
  world.cpp
  scene.cpp
  number_text.cpp
  builders.cpp
  annulus.cpp
  profiles.cpp
  contact_census.cpp
  checkpoint.cpp
  protocol.cpp
  run_state.cpp
  atomic_file.cpp
  input_file.cpp
  structure.cpp
  layer_map.cpp
  threads.cpp
)
# Its own root only (cmake/header_roots.cmake): sim/ sees nothing above it.
target_include_directories(couette_sim PUBLIC ${COUETTE_INCLUDE_ROOTS}/sim)
target_link_libraries(couette_sim PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
# OpenMP (GCC's libgomp, a Debian package that comes with the compiler): the step's loops are
# plain `parallel for` over independent pairs and grains with static schedules, which is what
# OpenMP does with no code of ours (a persistent, spinning team; no pool or barrier to write).
# Under ThreadSanitizer it is left out (libgomp is not instrumented, so TSan would report its
# own barriers): the pragmas then compile to the serial loops, and `omp simd` still applies.
# WebAssembly has no OpenMP runtime either (the browser build, cmake/web.cmake): the same.
# -fno-math-errno: sqrt becomes one instruction, without the errno branch (nothing here reads
# errno); values are unchanged. -ffp-contract=off: no fused multiply-add unless written, so a
# result does not depend on whether the target has FMA (COUETTE_NATIVE) and a checkpoint
# continues bit for bit on another machine of the same build.
if(COUETTE_TSAN OR EMSCRIPTEN)
  target_compile_options(couette_sim PRIVATE -fopenmp-simd -fno-math-errno -ffp-contract=off)
else()
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(couette_sim PRIVATE OpenMP::OpenMP_CXX)
  target_compile_options(couette_sim PRIVATE -fno-math-errno -ffp-contract=off)
endif()
# COUETTE_ENERGY_LEDGER=OFF: the ledger's code is compiled out (World::kLedgerBuilt), so the
# feature-off benchmark can compare the ledger switched off with a build that has none.
if(NOT COUETTE_ENERGY_LEDGER)
  target_compile_definitions(couette_sim PRIVATE COUETTE_ENERGY_LEDGER=0)
endif()
