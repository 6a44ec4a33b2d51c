# planner/: the H-CPP environment and the planners. Depends on grid only. Torch is linked here but
# its headers may only be included from planner/rl/*.cpp.
add_library(hcpp_planner STATIC
  planner.cpp
)
target_link_libraries(hcpp_planner PUBLIC hcpp_grid nlohmann_json::nlohmann_json
                      PRIVATE Eigen3::Eigen hcpp_warnings)
