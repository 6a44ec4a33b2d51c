add_executable(hcpp_experiment_tests
  comparison_test.cpp
  statistics_test.cpp
  tables_test.cpp
)
target_link_libraries(hcpp_experiment_tests PRIVATE hcpp_experiment GTest::gtest_main
                      hcpp_warnings)
gtest_discover_tests(hcpp_experiment_tests DISCOVERY_TIMEOUT 60)
