# The simulation thread and the snapshot hand-off: no GL, so the ThreadSanitizer test links
# only this and the core.
add_library(couette_simthread STATIC sim_thread.cpp snapshot_fill.cpp live_couette.cpp steady_start.cpp)
target_include_directories(couette_simthread PUBLIC ${COUETTE_INCLUDE_ROOTS}/app)
target_link_libraries(couette_simthread PUBLIC couette_sim Threads::Threads)

# Headless recording (`couette run --frames`) and the window (GLFW + ImGui, `couette gui`),
# each only where its part of the display stack is built (COUETTE_BUILD_RENDER, _GUI).
if(COUETTE_BUILD_RENDER)
  set(couette_app_sources headless.cpp)
  set(couette_app_libs couette_simthread couette_render)
  if(COUETTE_BUILD_GUI)
    # Debian's libimgui.a also holds a GLFW backend; we compile the shipped source next to
    # our OpenGL3 one so both backends come from the same sources and flags (see render/).
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
    add_library(couette_imgui_glfw STATIC ${IMGUI_BACKENDS}/imgui_impl_glfw.cpp)
    target_compile_options(couette_imgui_glfw PRIVATE -w)
    target_link_libraries(couette_imgui_glfw PUBLIC couette_imgui_gl3 PkgConfig::GLFW)
    list(APPEND couette_app_sources gui.cpp gui_window.cpp gui_state.cpp gui_keys.cpp gui_help.cpp status_json.cpp
      panel_controls.cpp panel_status.cpp panel_output.cpp panel_plots.cpp panel_grains.cpp
      panel_layer_map.cpp panel_inspector.cpp)
    list(APPEND couette_app_libs couette_imgui_glfw)
  endif()
  add_library(couette_app STATIC ${couette_app_sources})
  target_link_libraries(couette_app PUBLIC ${couette_app_libs})
endif()

# Campaign files: the parser alone, so a fuzz harness can link it.
add_library(couette_campaign_file STATIC campaign_file.cpp)
target_include_directories(couette_campaign_file PUBLIC ${COUETTE_INCLUDE_ROOTS}/app)
target_link_libraries(couette_campaign_file PUBLIC couette_sim tomlplusplus::tomlplusplus)

add_executable(couette main.cpp couette_commands.cpp interrupt.cpp box_steps.cpp vtk_output.cpp converge_command.cpp
               campaign_command.cpp campaign_state.cpp campaign_report.cpp)
target_link_libraries(couette PRIVATE couette_simthread couette_sim couette_campaign_file CLI11::CLI11 $<TARGET_NAME_IF_EXISTS:couette_app>)
target_compile_definitions(couette PRIVATE
  COUETTE_HAVE_RENDER=$<BOOL:${COUETTE_BUILD_RENDER}> COUETTE_HAVE_GUI=$<BOOL:${COUETTE_BUILD_GUI}>)
# The default command finds assets/scenes/couette_R25.toml here when not run from a checkout.
target_compile_definitions(couette PRIVATE COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `cmake --install build --prefix P`: P/bin/couette and its scenes in P/share/couette/assets/,
# where main.cpp looks beside the binary. The shaders are compiled into the binary.
include(GNUInstallDirs)
set(COUETTE_INSTALL_DATA ${CMAKE_INSTALL_DATADIR}/couette)
target_compile_definitions(couette PRIVATE COUETTE_INSTALL_DATA_REL="${COUETTE_INSTALL_DATA}")
install(TARGETS couette RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/scenes DESTINATION ${COUETTE_INSTALL_DATA}/assets)
