#pragma once
#include <iosfwd>
#include <string>

#include "grid/route.h"

namespace hcpp::cli {

// The metrics block `hcpp plan` and `hcpp info ROUTE` print.
void printRouteMetrics(std::ostream& out, const grid::Route& route);

// "the route is incomplete: <why>; no mission is written" for a route that is not complete:
// the one-line reason plan, run and export give before exiting with kExitPlanning.
std::string incompleteRouteMessage(const grid::Route& route);

}  // namespace hcpp::cli
