# libFuzzer targets (-DHCPP_FUZZ=ON, clang; scripts/fuzz.sh builds and runs them). Each links
# only the code it reads with, so a fuzz build compiles grid/, planner/ and a few files, not
# libtorch's agent or the CLI.
function(hcpp_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE hcpp_warnings)
endfunction()

hcpp_fuzz_target(hcpp_fuzz_map fuzz_map.cpp)
target_link_libraries(hcpp_fuzz_map PRIVATE hcpp_grid)

hcpp_fuzz_target(hcpp_fuzz_route fuzz_route.cpp ${PROJECT_SOURCE_DIR}/cli/route_check.cpp)
target_link_libraries(hcpp_fuzz_route PRIVATE hcpp_planner)
target_compile_definitions(hcpp_fuzz_route PRIVATE
  HCPP_FUZZ_ROUTE_MAP="${CMAKE_CURRENT_SOURCE_DIR}/route_map.map")

# The settings tree of `hcpp config check`: its sections' registration code, without the rest of
# the RL and export libraries.
hcpp_fuzz_target(hcpp_fuzz_config fuzz_config.cpp
  ${PROJECT_SOURCE_DIR}/cli/settings_tree.cpp
  ${PROJECT_SOURCE_DIR}/cli/taskmap_settings.cpp
  ${PROJECT_SOURCE_DIR}/planner/rl/rl_settings.cpp
  ${PROJECT_SOURCE_DIR}/geo/export_settings.cpp
  ${PROJECT_SOURCE_DIR}/geo/taskmap_options.cpp)
target_link_libraries(hcpp_fuzz_config PRIVATE hcpp_planner CLI11::CLI11)

hcpp_fuzz_target(hcpp_fuzz_geotiff fuzz_geotiff.cpp)
target_link_libraries(hcpp_fuzz_geotiff PRIVATE hcpp_grid)
