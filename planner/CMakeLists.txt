# planner/: the H-CPP environment and the planners. Depends on grid only. Torch headers may only
# be included from planner/rl/*.cpp.
add_library(hcpp_planner STATIC
  classical_planners.cpp
  coverage_bound.cpp
  environment.cpp
  grid_paths.cpp
  energy_model.cpp
  load_search.cpp
  map_generator.cpp
  metrics.cpp
  observation.cpp
  recharge_schedule.cpp
  route_executor.cpp
  station_hops.cpp
  settings.cpp
  swath_planner.cpp
  validator.cpp
  visit_order.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(hcpp_planner PUBLIC hcpp_grid PRIVATE hcpp_warnings Threads::Threads)

# The learned planners (libtorch) in their own library.
add_subdirectory(rl)
