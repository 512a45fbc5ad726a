# The browser build (Emscripten, `scripts/build-web.sh`): the same sim/ as the native build,
# compiled to WebAssembly. What has no meaning in a browser (OSMesa, ffmpeg, the CLI, campaigns,
# Slurm, VTK files) is not part of this list.
#
# The header-only libraries come from Debian's /usr/include, but /usr/include itself must never
# be an include directory here (its glibc headers would shadow Emscripten's libc): each library
# gets a root of its own under build/include/webdeps holding a link to its folder, the way
# cmake/header_roots.cmake gives each layer its own root.
set(COUETTE_WEBDEPS ${CMAKE_BINARY_DIR}/include/webdeps)
function(couette_webdep target)
  string(REPLACE "::" "_" lib ${target}) # no colon in a path: make's dependency files split at it
  set(root ${COUETTE_WEBDEPS}/${lib})
  foreach(p IN LISTS ARGN)
    get_filename_component(name ${p} NAME)
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${p} ${root}/${name} SYMBOLIC)
  endforeach()
  add_library(${lib} INTERFACE)
  target_include_directories(${lib} SYSTEM INTERFACE ${root})
  add_library(${target} ALIAS ${lib})
endfunction()
couette_webdep(Eigen3::Eigen /usr/include/eigen3/Eigen)
couette_webdep(tomlplusplus::tomlplusplus /usr/include/toml++)
couette_webdep(nlohmann_json::nlohmann_json /usr/include/nlohmann)

# Exceptions are the core's error path (SceneError, CheckpointError): Emscripten does not catch
# them unless asked. -fexceptions (the JavaScript-based scheme) is the one that works with
# threads in Emscripten 3.1.6; -fwasm-exceptions with -pthread catches nothing.
# No -msimd128: measured on the 1500-grain box, 8.1e6 particle-steps/s with it against 8.3e6
# without (one run each, loaded 2-core machine): the pair loop's gathers do not vectorise.
add_compile_options(-fexceptions -pthread)
add_link_options(-fexceptions -pthread)
add_library(Threads::Threads INTERFACE IMPORTED)

include(cmake/header_roots.cmake)
add_subdirectory(sim)

# The trajectory of the wasm build against the native one (tests/web/trajectory.cpp): run by
# node with the host's files (NODERAWFS), so it reads the shipped steady state where it lies.
add_executable(couette_trajectory tests/web/trajectory.cpp)
target_link_libraries(couette_trajectory PRIVATE couette_sim)
target_link_options(couette_trajectory PRIVATE -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=1
                    -sPROXY_TO_PTHREAD=1)
