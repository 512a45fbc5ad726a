find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(couette_tests
  test_contact_law.cpp
  # DEM-core verification suite (issue 2)
  test_collisions.cpp
  test_oblique.cpp
  test_conservation.cpp
  test_integrators.cpp
  test_frame.cpp
  test_regression.cpp
  test_neighbours.cpp
  test_cli.cpp
  # annular cell (issue 3)
  test_annulus.cpp
  test_profiles.cpp
  test_checkpoint.cpp
  # the wall's structure (issue 10)
  test_wall_structure.cpp
  # threads of the step (issue 7)
  test_threads.cpp
)
target_link_libraries(couette_tests PRIVATE couette_sim GTest::gtest GTest::gtest_main)
# The CLI tests run the built `couette`; the regression test reads its stored reference.
add_dependencies(couette_tests couette)
target_compile_definitions(couette_tests PRIVATE
  COUETTE_EXE="$<TARGET_FILE:couette>"
  COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COUETTE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(couette_tests DISCOVERY_TIMEOUT 60)

# Writes tests/data/regression_packing.txt (run by hand, once; see the file's header).
add_executable(couette_gen_regression EXCLUDE_FROM_ALL data/gen_regression.cpp)
target_link_libraries(couette_gen_regression PRIVATE couette_sim)

# --- Rendering (render/): offscreen pixels, PNG, movie --------------------------------------
add_executable(couette_render_tests test_render.cpp test_headless.cpp test_render_structure.cpp)
target_link_libraries(couette_render_tests PRIVATE couette_app GTest::gtest GTest::gtest_main)
target_include_directories(couette_render_tests PRIVATE ${PROJECT_SOURCE_DIR})
set(COUETTE_GL_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
gtest_discover_tests(couette_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${COUETTE_GL_TEST_ENV}")

# Preview pictures of synthetic snapshots, for looking at the output (not a test).
add_executable(render_preview render_preview.cpp)
target_link_libraries(render_preview PRIVATE couette_render)

# The simulation thread and snapshot hand-off, without GL so ThreadSanitizer sees only our
# threads (configure with -DCOUETTE_TSAN=ON and run this binary).
add_executable(couette_simthread_tests test_sim_thread.cpp test_steady_start.cpp)
target_link_libraries(couette_simthread_tests PRIVATE couette_simthread GTest::gtest GTest::gtest_main)
target_include_directories(couette_simthread_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(couette_simthread_tests PRIVATE COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(couette_simthread_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(bench)

# The real window under a virtual X server; scripts/install-deps.sh brings xvfb-run.
find_program(XVFB_RUN xvfb-run REQUIRED)
add_executable(couette_check_screenshot check_screenshot.cpp)
target_link_libraries(couette_check_screenshot PRIVATE couette_render)
add_test(NAME gui_screenshot_under_xvfb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui_screenshot.sh $<TARGET_FILE:couette> $<TARGET_FILE:couette_check_screenshot>
                 ${PROJECT_SOURCE_DIR}/assets/scenes/couette_R25.toml ${CMAKE_CURRENT_BINARY_DIR}/gui_screenshot.png
                 ${CMAKE_CURRENT_BINARY_DIR}/cache)
# GLX loads and unloads its driver with dlopen/dlclose, so LeakSanitizer sees the driver's
# allocations from an unloaded "<unknown module>" that no suppression can name: leak checking
# is off for this one process; address and undefined-behaviour checks stay on.
set_tests_properties(gui_screenshot_under_xvfb PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
