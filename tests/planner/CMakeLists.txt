add_executable(hcpp_planner_tests
  environment_test.cpp
  map_generator_test.cpp
  observation_test.cpp
  physical_model_test.cpp
  planner_conformance_test.cpp
  settings_test.cpp
  swath_planner_test.cpp
  visit_order_test.cpp
)
target_link_libraries(hcpp_planner_tests PRIVATE hcpp_planner GTest::gtest_main hcpp_warnings)
target_compile_definitions(hcpp_planner_tests PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hcpp_planner_tests DISCOVERY_TIMEOUT 60)
