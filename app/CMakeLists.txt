# The simulation thread and the snapshot hand-off: no GL, so the ThreadSanitizer test links
# only this and the core.
add_library(couette_simthread STATIC sim_thread.cpp snapshot_fill.cpp live_couette.cpp steady_start.cpp)
target_link_libraries(couette_simthread PUBLIC couette_sim Threads::Threads)

# Window (GLFW + ImGui) and headless recording: what `couette gui` and `couette run --frames`
# call. Debian's libimgui.a also holds a GLFW backend; we compile the shipped source next to
# our OpenGL3 one so both backends come from the same sources and flags (see render/).
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
add_library(couette_imgui_glfw STATIC ${IMGUI_BACKENDS}/imgui_impl_glfw.cpp)
target_compile_options(couette_imgui_glfw PRIVATE -w)
target_link_libraries(couette_imgui_glfw PUBLIC couette_imgui_gl3 PkgConfig::GLFW)

add_library(couette_app STATIC gui.cpp gui_window.cpp gui_state.cpp gui_keys.cpp status_json.cpp
  panel_controls.cpp panel_status.cpp panel_output.cpp panel_plots.cpp panel_grains.cpp
  panel_layer_map.cpp panel_inspector.cpp headless.cpp)
target_link_libraries(couette_app PUBLIC couette_simthread couette_render couette_imgui_glfw)

add_executable(couette main.cpp couette_commands.cpp)
target_link_libraries(couette PRIVATE couette_app couette_sim CLI11::CLI11)
# The default command finds assets/scenes/couette_R25.toml here when not run from a checkout.
target_compile_definitions(couette PRIVATE COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
