#pragma once
// Route metrics exactly as the paper's Table 5 and section 5 use them (docs/algorithms.md).
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/energy_model.h"

namespace hcpp::planner {

// Recomputes every metric from the steps alone (events as recorded, priority order replayed on
// the map). `excluded` are task cells no route can cover (walled off, beyond battery range): they
// do not hold back lower levels. obstacle_entries counts steps onto obstacles or off the map.
// `model` gives the flight time and litres (speeds, turn time, dose per cell).
grid::RouteMetrics computeMetrics(const grid::TaskMap& map,
                                  const std::vector<grid::RouteStep>& steps,
                                  const std::vector<grid::Cell>& excluded,
                                  const EnergyModel& model);

// The airborne seconds of each move, turn included, as RouteMetrics::flight_time_s adds them up
// (no turn on a take-off, the route's start or a station after a recharge): what a leg of the
// route takes, for the exports' times.
std::vector<double> stepSeconds(const std::vector<grid::RouteStep>& steps,
                                const EnergyModel& model);

}  // namespace hcpp::planner
