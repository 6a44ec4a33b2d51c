add_executable(hcpp_planner_rl_tests
  agent_test.cpp
  general_model_test.cpp
  training_test.cpp
)
target_link_libraries(hcpp_planner_rl_tests PRIVATE hcpp_planner_rl hcpp_planner GTest::gtest_main
                      hcpp_warnings)
target_compile_definitions(hcpp_planner_rl_tests PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hcpp_planner_rl_tests DISCOVERY_TIMEOUT 60)
