# experiment/: the experiment harness of `hcpp compare` and `hcpp sensitivity`: the runs over
# maps x algorithms x seeds with their kept records (the resume rule of solve/), statistics over
# seeds, the Markdown and CSV tables and the data of the paper's figures. Depends on grid, planner,
# planner/rl (training, no torch headers) and solve; drawing the figures is the caller's (geo/).
add_library(hcpp_experiment STATIC
  comparison.cpp
  run_record.cpp
  sensitivity.cpp
  statistics.cpp
  tables.cpp
)
target_link_libraries(hcpp_experiment PUBLIC hcpp_grid hcpp_planner hcpp_planner_rl hcpp_solve
                      nlohmann_json::nlohmann_json PRIVATE hcpp_warnings)
