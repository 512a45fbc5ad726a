find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(couette_tests
  test_contact_law.cpp
  # annular cell (issue 3)
  test_annulus.cpp
  test_profiles.cpp
  test_checkpoint.cpp
)
target_link_libraries(couette_tests PRIVATE couette_sim GTest::gtest GTest::gtest_main)
# The annulus smoke test runs the couette command itself.
add_dependencies(couette_tests couette)
target_compile_definitions(couette_tests PRIVATE COUETTE_BIN="$<TARGET_FILE:couette>" COUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(couette_tests DISCOVERY_TIMEOUT 60)
