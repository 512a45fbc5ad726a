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
