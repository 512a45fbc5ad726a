find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(couette_tests
  test_contact_law.cpp
)
target_link_libraries(couette_tests PRIVATE couette_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(couette_tests DISCOVERY_TIMEOUT 60)

# --- Rendering (render/): offscreen pixels, PNG, movie --------------------------------------
add_executable(couette_render_tests test_render.cpp test_headless.cpp)
target_link_libraries(couette_render_tests PRIVATE couette_app GTest::gtest GTest::gtest_main)
target_include_directories(couette_render_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(couette_render_tests DISCOVERY_TIMEOUT 60)

# Preview pictures of synthetic snapshots, for looking at the output (not a test).
add_executable(render_preview render_preview.cpp)
target_link_libraries(render_preview PRIVATE couette_render)

# The simulation thread and snapshot hand-off, without GL so ThreadSanitizer sees only our
# threads (configure with -DCOUETTE_TSAN=ON and run this binary).
add_executable(couette_simthread_tests test_sim_thread.cpp)
target_link_libraries(couette_simthread_tests PRIVATE couette_simthread GTest::gtest GTest::gtest_main)
target_include_directories(couette_simthread_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(couette_simthread_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(bench)

find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  add_test(NAME gui_screenshot_under_xvfb
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui_screenshot.sh $<TARGET_FILE:couette>
                   ${PROJECT_SOURCE_DIR}/assets/scenes/collision.toml ${CMAKE_CURRENT_BINARY_DIR}/gui_screenshot.png)
endif()
