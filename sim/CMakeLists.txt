# The simulation core: no GL, GLFW or ImGui here.
add_library(couette_sim STATIC
  contact_law.cpp
  neighbours.cpp
  world.cpp
  scene.cpp
  builders.cpp
  annulus.cpp
  profiles.cpp
  checkpoint.cpp
  protocol.cpp
)
# Its own root only (cmake/header_roots.cmake): sim/ sees nothing above it.
target_include_directories(couette_sim PUBLIC ${COUETTE_INCLUDE_ROOTS}/sim)
target_link_libraries(couette_sim PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
# -fopenmp-simd: `#pragma omp simd` in the integrators (vectorised reductions), no OpenMP
# runtime linked. -fno-math-errno: sqrt becomes one instruction, without the errno branch
# (nothing here reads errno); values are unchanged. -ffp-contract=off: no fused multiply-add
# unless written, so a result does not depend on whether the target has FMA (COUETTE_NATIVE) and
# a checkpoint continues bit for bit on another machine of the same build.
target_compile_options(couette_sim PRIVATE -fopenmp-simd -fno-math-errno -ffp-contract=off)
