# Google Benchmark programs; each module's benchmarks are one executable.
add_executable(hcpp_planner_bench planner_bench.cpp)
target_link_libraries(hcpp_planner_bench PRIVATE hcpp_planner benchmark::benchmark hcpp_warnings)
target_compile_definitions(hcpp_planner_bench PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Learned planners: updates/s and greedy action latency (docs/benchmarks.md, "Learned planners").
add_executable(hcpp_rl_bench rl_bench.cpp)
target_link_libraries(hcpp_rl_bench PRIVATE hcpp_planner_rl benchmark::benchmark hcpp_warnings)
target_compile_definitions(hcpp_rl_bench PRIVATE HCPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
