# One test executable per module, each registered with gtest_discover_tests so `ctest -R` works.
add_subdirectory(grid)
add_subdirectory(cli)
