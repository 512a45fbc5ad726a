# Checks of the build itself (included from tests/CMakeLists.txt).

# --- Layering: a layer cannot reach the headers above it ------------------------------------
# Each check compiles tests/layering/include_one.cpp with exactly the include directories that a
# layer's own sources get, and expects the compiler to say the header is not there. A control
# compiles what the layer may include, so a broken check cannot pass by failing for another
# reason. The builds share the build tree, hence the resource lock.
function(couette_layering_check name layer header expect_ok)
  add_library(layering_${name} OBJECT EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/layering/include_one.cpp)
  target_include_directories(layering_${name} PRIVATE $<TARGET_PROPERTY:${layer},INCLUDE_DIRECTORIES>)
  target_compile_definitions(layering_${name} PRIVATE COUETTE_LAYERING_HEADER="${header}")
  add_test(NAME layering.${name} COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_${name})
  get_filename_component(file ${header} NAME)
  if(expect_ok)
    set_tests_properties(layering.${name} PROPERTIES LABELS unit RESOURCE_LOCK build_tree)
  else()
    set_tests_properties(layering.${name} PROPERTIES LABELS unit RESOURCE_LOCK build_tree
                         PASS_REGULAR_EXPRESSION "${file}: No such file")
  endif()
endfunction()
couette_layering_check(sim_cannot_see_app couette_sim app/live/sim_thread.hpp FALSE)
couette_layering_check(sim_sees_itself couette_sim sim/protocol.hpp TRUE)
# app/: run <- live <- gui, record <- gui, run <- study (app/CMakeLists.txt).
couette_layering_check(run_cannot_see_live couette_run app/live/sim_thread.hpp FALSE)
couette_layering_check(run_cannot_see_study couette_run app/study/campaign/campaign_file.hpp FALSE)
couette_layering_check(run_sees_sim couette_run sim/world.hpp TRUE)
couette_layering_check(live_sees_run couette_live app/run/steady_start.hpp TRUE)
couette_layering_check(campaign_cannot_see_live couette_campaign app/live/sim_thread.hpp FALSE)
couette_layering_check(converge_cannot_see_campaign couette_converge app/study/campaign/campaign_state.hpp FALSE)
if(COUETTE_BUILD_RENDER)
  couette_layering_check(sim_cannot_see_render couette_sim render/renderer.hpp FALSE)
  couette_layering_check(render_cannot_see_world couette_render sim/world.hpp FALSE)
  couette_layering_check(render_cannot_see_app couette_render app/live/sim_thread.hpp FALSE)
  couette_layering_check(render_sees_snapshot couette_render sim/snapshot.hpp TRUE)
  couette_layering_check(run_cannot_see_render couette_run render/renderer.hpp FALSE)
  couette_layering_check(live_cannot_see_render couette_live render/renderer.hpp FALSE)
  couette_layering_check(record_cannot_see_world couette_record sim/world.hpp FALSE)
endif()
if(COUETTE_BUILD_GUI)
  couette_layering_check(campaign_cannot_see_gui couette_campaign app/gui/gui_state.hpp FALSE)
  couette_layering_check(record_cannot_see_gui couette_record app/gui/gui_state.hpp FALSE)
  couette_layering_check(gui_sees_live couette_gui app/live/live_couette.hpp TRUE)
endif()

# --- Installation: `cmake --install` to a temporary prefix, then run from there -------------
add_test(NAME install.runs_a_scene_from_the_prefix
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_check
                 $<BOOL:${COUETTE_BUILD_RENDER}>)
set_tests_properties(install.runs_a_scene_from_the_prefix PROPERTIES LABELS unit ENVIRONMENT "${COUETTE_TEST_ENV}")

# --- The core-only build looks for no part of the display stack -----------------------------
# Whatever a configure looks for leaves entries in CMakeCache.txt (find_package's *_DIR,
# find_program's paths, pkg_check_modules' __pkg_config_checked_*): none may name one.
if(NOT COUETTE_BUILD_RENDER AND NOT COUETTE_BUILD_GUI)
  add_test(NAME build.core_configure_looks_for_no_gl
           COMMAND sh -c "! grep -iE '^[^/#][^=]*(osmesa|glfw|imgui|glad|opengl|egl|glx|png|pkg_config)' '${CMAKE_BINARY_DIR}/CMakeCache.txt'")
  set_tests_properties(build.core_configure_looks_for_no_gl PROPERTIES LABELS unit)
endif()
