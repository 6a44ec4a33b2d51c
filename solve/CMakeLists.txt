# solve/: the one "solve a problem" pipeline (planner from the registry -> plan -> validate ->
# route.json) and the one resume rule that plan, run, compare and sensitivity share. Depends on
# grid, planner and planner/rl (which adds the learned planners to the registry); no torch here.
add_library(hcpp_solve STATIC
  resumable_training.cpp
  resume_book.cpp
  solve.cpp
)
target_link_libraries(hcpp_solve PUBLIC hcpp_grid hcpp_planner hcpp_planner_rl
                      nlohmann_json::nlohmann_json PRIVATE hcpp_warnings)
