find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(couette_tests
  test_contact_law.cpp
)
target_link_libraries(couette_tests PRIVATE couette_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(couette_tests DISCOVERY_TIMEOUT 60)
add_subdirectory(bench)
