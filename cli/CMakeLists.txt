# cli/: the `hcpp` command. The commands live in hcpp_cli so tests can call them in-process;
# main.cpp only wires them to the real terminal.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/cli/version.h @ONLY)

# Each subcommand is one cmd_*.cpp, registered in app.cpp's kCommands.
file(GLOB HCPP_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(hcpp_cli STATIC
  app.cpp
  generator_options.cpp
  interrupt.cpp
  route_check.cpp
  route_summary.cpp
  settings_tree.cpp
  task_map_loader.cpp
  taskmap_settings.cpp
  taskmap_stage.cpp
  training_support.cpp
  ${HCPP_CLI_COMMANDS}
)
target_include_directories(hcpp_cli PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(hcpp_cli PUBLIC hcpp_grid hcpp_geo hcpp_planner hcpp_planner_rl hcpp_solve
                      hcpp_experiment
                      PRIVATE CLI11::CLI11
                      nlohmann_json::nlohmann_json hcpp_warnings)

add_executable(hcpp main.cpp)
target_link_libraries(hcpp PRIVATE hcpp_cli hcpp_warnings)
