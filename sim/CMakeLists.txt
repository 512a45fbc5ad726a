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
  structure.cpp
  layer_map.cpp
)
target_include_directories(couette_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(couette_sim PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
# -fopenmp-simd: `#pragma omp simd` in the integrators (vectorised reductions), no OpenMP
# runtime linked. -fno-math-errno: sqrt becomes one instruction, without the errno branch
# (nothing here reads errno); values are unchanged.
target_compile_options(couette_sim PRIVATE -fopenmp-simd -fno-math-errno)
