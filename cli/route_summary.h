#pragma once
#include <iosfwd>

#include "grid/route.h"

namespace hcpp::cli {

// The metrics block `hcpp plan` and `hcpp info ROUTE` print.
void printRouteMetrics(std::ostream& out, const grid::Route& route);

}  // namespace hcpp::cli
