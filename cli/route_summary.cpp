// The route summary printed by plan, info and run (and written into run's summary.md).
#include "cli/route_summary.h"

#include <iomanip>
#include <ostream>

namespace hcpp::cli {

void printRouteMetrics(std::ostream& out, const grid::Route& route) {
  const grid::RouteMetrics& m = route.metrics;
  const bool si = route.energy_units == "si";
  const bool complete = route.status == grid::RouteStatus::Complete;
  out << std::fixed << std::setprecision(4);
  out << "  status               " << grid::routeStatusName(route.status);
  if (!route.status_message.empty()) out << " (" << route.status_message << ")";
  out << "\n";
  out << std::setprecision(1);
  out << "  sorties              " << m.sorties << " (take-off to landing)\n";
  out << "  flight time          " << m.flight_time_s / 60.0 << " min\n";
  out << "  sprayed              " << std::setprecision(2) << m.sprayed_l
      << (si ? " L" : " payload units") << "\n";
  out << "  turns                ";
  if (m.manoeuvres >= 0) out << m.manoeuvres << " (a U-turn counts once; ";
  else out << "(";
  out << m.turns << " heading changes, " << std::setprecision(0) << m.turn_angle_deg
      << " degrees in all)\n";
  if (m.passes >= 0) out << "  passes               " << m.passes << " (straight spraying lines)\n";
  out << "  path length          " << m.path_length << " steps";
  // A gap or an efficiency of a route that leaves cells out would compare it with complete ones.
  if (complete) out << " (lower bound " << m.task_cells << ", gap " << m.lower_bound_gap << ")";
  out << "\n";
  out << "  covered              " << m.covered << " / " << m.task_cells << " task cells\n";
  out << std::setprecision(4);
  if (complete) {
    out << "  coverage efficiency  " << m.coverage_efficiency << "\n";
  } else {
    out << "  coverage efficiency  n/a (incomplete route)\n";
  }
  out << "  redundancy rate      " << std::setprecision(2) << 100.0 * m.redundancy_rate << " % ("
      << m.repeats << " repeated visits)\n";
  if (m.transit_over_sprayed >= 0) {
    out << "  transit over sprayed " << std::setprecision(2) << 100.0 * m.transit_over_sprayed
        << " % of the moves that spray nothing\n";
  }
  out << "  coverage rate        " << 100.0 * m.coverage_rate << " %\n";
  out << "  recharges            " << m.recharges << "\n";
  out << "  energy used          " << m.energy_used << (si ? " Wh" : "") << "\n";
  out << "  distance             " << std::setprecision(1) << m.distance_m << " m\n";
  out << "  priority violations  " << m.priority_violations << "\n";
  out << "  planning time        " << std::setprecision(3) << route.planning_seconds << " s\n";
  out << std::defaultfloat;
}

std::string incompleteRouteMessage(const grid::Route& route) {
  const grid::RouteMetrics& m = route.metrics;
  std::string why = route.status_message.empty() ? std::string(grid::routeStatusName(route.status))
                                                 : route.status_message;
  return "the route is incomplete (" + std::to_string(m.covered) + " of " +
         std::to_string(m.task_cells) + " task cells covered): " + why;
}

}  // namespace hcpp::cli
