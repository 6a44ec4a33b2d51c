# One test executable per module, each registered with gtest_discover_tests so `ctest -R` works.
if(HCPP_BUILD_TESTS)
  add_subdirectory(grid)
  add_subdirectory(geo)
  add_subdirectory(planner)
  add_subdirectory(planner_rl)
  add_subdirectory(solve)
  add_subdirectory(experiment)
  add_subdirectory(cli)
endif()
# Benchmarks (Google Benchmark) are programs, not tests: -DHCPP_BUILD_BENCHMARKS=ON builds them;
# docs/benchmarks.md lists the commands.
if(HCPP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
