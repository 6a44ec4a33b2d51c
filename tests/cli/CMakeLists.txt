add_executable(hcpp_cli_tests
  cli_basics_test.cpp
  bad_input_conformance_test.cpp
  plan_cli_test.cpp
  compare_cli_test.cpp
  run_cli_test.cpp
  sensitivity_cli_test.cpp
  render_cli_test.cpp
  export_cli_test.cpp
  taskmap_cli_test.cpp
  taskmap_settings_test.cpp
  signal_cli_test.cpp
  ccc_cli_test.cpp
)
target_link_libraries(hcpp_cli_tests PRIVATE hcpp_cli GTest::gtest_main CLI11::CLI11
                      nlohmann_json::nlohmann_json hcpp_warnings)
target_compile_definitions(hcpp_cli_tests PRIVATE
  HCPP_EXE="$<TARGET_FILE:hcpp>"
  HCPP_VERSION="${PROJECT_VERSION}"
  HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hcpp_cli_tests hcpp)
gtest_discover_tests(hcpp_cli_tests DISCOVERY_TIMEOUT 60)
