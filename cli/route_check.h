#pragma once
// Re-checking a route file before trusting it: the replay `hcpp info ROUTE` reports and
// `hcpp export` requires, with the settings the route was planned with.
#include <string>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/settings.h"
#include "planner/validator.h"

namespace hcpp::cli {

// The planner settings recorded in the route's `settings` tree: every section the planner
// settings know (env, energy, ...) is read from it, missing ones keep their defaults, sections of
// other modules (export, training) are ignored. Throws InputError prefixed with
// "`route_source` (settings)" when a recorded value is unknown or out of range.
planner::PlannerSettings routePlannerSettings(const grid::Route& route,
                                              const std::string& route_source);

// Replays `route` from scratch on `map` (which must be the map it was planned on) with those
// settings: planner::validateRoute.
planner::ValidationReport validateRouteAsPlanned(const grid::TaskMap& map, const grid::Route& route,
                                                 const std::string& route_source);

// The one-line error for a route whose replay failed (`report` not ok): the file, the number of
// problems, the first one, and what to do. `hcpp info` and `hcpp export` both give it.
std::string replayFailureMessage(const planner::ValidationReport& report,
                                 const std::string& route_source);

}  // namespace hcpp::cli
