add_executable(hcpp_solve_tests
  solve_test.cpp
)
target_link_libraries(hcpp_solve_tests PRIVATE hcpp_solve GTest::gtest_main hcpp_warnings)
target_compile_definitions(hcpp_solve_tests PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hcpp_solve_tests DISCOVERY_TIMEOUT 60)
