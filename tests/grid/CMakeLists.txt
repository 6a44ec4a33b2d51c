add_executable(hcpp_grid_tests
  map_format_test.cpp
  task_map_test.cpp
  atomic_file_test.cpp
  route_test.cpp
)
target_link_libraries(hcpp_grid_tests PRIVATE hcpp_grid GTest::gtest_main hcpp_warnings)
target_compile_definitions(hcpp_grid_tests PRIVATE
  HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hcpp_grid_tests DISCOVERY_TIMEOUT 60)
