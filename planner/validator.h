#pragma once
// An independent check of a route against its task map and settings, used by every planner's
// tests (the conformance suite) and by `hcpp info ROUTE`. It shares no code with the planners'
// environment stepping: it replays the route from scratch.
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/settings.h"

namespace hcpp::planner {

struct ValidationReport {
  std::vector<std::string> problems;  // one line each; empty means the route is valid
  bool ok() const { return problems.empty(); }
};

// Checks: every move is one 8-neighbour step inside the map and never onto an obstacle; the
// battery never goes below zero and follows the energy model (exactly when the noise is off);
// recharges happen only on stations; each step's event is what the priority rule says; no
// priority violations; the reported metrics equal the ones recomputed from the steps.
ValidationReport validateRoute(const grid::TaskMap& map, const grid::Route& route,
                               const PlannerSettings& settings);

}  // namespace hcpp::planner
