// The route summary printed by plan, info and run (and written into run's summary.md).
#include "cli/route_summary.h"

#include <algorithm>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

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
  // A load below a full tank is what the operator must put in before each sortie.
  // (Read defensively: route.json comes from anywhere, and this is printed before it is checked.)
  const nlohmann::json uav =
      route.settings.is_object() ? route.settings.value("uav", nlohmann::json()) : nlohmann::json();
  auto number = [&uav](const char* key) {
    return uav.is_object() && uav.contains(key) && uav[key].is_number() ? uav[key].get<double>()
                                                                        : 0.0;
  };
  const bool chosen = uav.is_object() && uav.contains("auto_load") &&
                      uav["auto_load"].is_boolean() && uav["auto_load"].get<bool>();
  if (si && number("load_l") > 0) {
    out << std::setprecision(1) << "  load per sortie      " << number("load_l") << " L";
    if (number("tank_l") > 0) out << " of a " << number("tank_l") << " L tank";
    out << (chosen ? " (chosen by uav.auto_load)" : " (uav.load_l)") << "\n";
  } else if (si && chosen) {
    out << "  load per sortie      a full tank (chosen by uav.auto_load)\n";
  }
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

std::string partialLoadHint(const grid::Route& route, const planner::PlannerSettings& settings) {
  // (A load_l equal to the tank is a full tank too.)
  const bool load_chosen = settings.uav.auto_load ||
                           (settings.uav.load_l > 0 && settings.uav.load_l < settings.uav.tank_l);
  // An incomplete route has its own message, which says what to change.
  if (route.energy_units != "si" || load_chosen || route.status != grid::RouteStatus::Complete) {
    return "";
  }
  std::vector<double> landing_litres;
  for (std::size_t i = 1; i < route.steps.size(); ++i) {
    if (route.steps[i].event == grid::StepEvent::Recharge) {
      landing_litres.push_back(route.steps[i - 1].payload);
    }
  }
  if (landing_litres.size() < 2) return "";
  std::nth_element(landing_litres.begin(), landing_litres.begin() + landing_litres.size() / 2,
                   landing_litres.end());
  const double median = landing_litres[landing_litres.size() / 2];
  const double tank = settings.uav.tank_l;
  if (median <= 0.25 * tank) return "";
  std::ostringstream hint;
  hint << std::fixed << std::setprecision(1) << "half of the " << landing_litres.size()
       << " landings for a refill come back with more than " << median << " of the " << tank
       << " L: the battery, not the tank, ends those sorties; --set "
       << (settings.uav.load_l > 0 ? "uav.load_l=0 " : "")
       << "uav.auto_load=true searches the lighter load that flies the field fastest (it plans "
          "about 8 times)";
  return hint.str();
}

std::string missionSwathRefusal(const std::string& swath_warning) {
  return swath_warning + "; a mission would not spray what the route plans, so none is written";
}

std::string paperUnitsMissionWarning(const grid::TaskMap& map) {
  std::ostringstream text;
  text << "the route is in the paper's per-cell units (--preset paper): its missions fly each "
       << map.geo().cell_size
       << " m cell as one line, which no sprayer's swath covers; they draw the paper's route, "
          "not a spray job (plan without --preset paper for one)";
  return text.str();
}

std::string routeLoadNote(const grid::Route& route, const planner::PlannerSettings& planned) {
  if (route.energy_units != "si" || planned.uav.load_l <= 0 ||
      planned.uav.load_l >= planned.uav.tank_l) {
    return "";
  }
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << "load " << planned.uav.load_l
       << " L before every sortie, the first too, not a full " << planned.uav.tank_l
       << " L tank: the route was planned with that load";
  return text.str();
}

std::string missionAltitudeWarning(const geo::ExportSettings& settings) {
  const double altitude = settings.altitude_m;
  if (altitude >= 1.5 && altitude <= 30) return "";
  std::ostringstream text;
  text << "export.altitude_m " << altitude << " m: "
       << (altitude < 1.5 ? "the UAV would fly in the crop"
                          : "the spray would drift off the swath it was planned for")
       << "; spray UAVs fly about 2-5 m above the crop, and every leg, transits too, is flown at "
          "this one altitude";
  return text.str();
}

std::string plannedSpeedsRefusal(const geo::ExportSettings& given,
                                 const planner::UavSettings& planned,
                                 const grid::SettingsRegistry& registry) {
  const bool spray_given = registry.assigned("export.speed_m_s") &&
                           std::abs(given.speed_m_s - planned.spray_speed_m_s) > 1e-9;
  const bool transit_given = registry.assigned("export.transit_speed_m_s") &&
                             std::abs(given.transit_speed_m_s - planned.transit_speed_m_s) > 1e-9;
  if (!spray_given && !transit_given) return "";
  std::ostringstream message;
  message << (spray_given ? "export.speed_m_s (--speed) " : "export.transit_speed_m_s ")
          << (spray_given ? given.speed_m_s : given.transit_speed_m_s)
          << " m/s: a physical route's missions fly the speeds it was planned with "
             "(uav.spray_speed_m_s "
          << planned.spray_speed_m_s << ", uav.transit_speed_m_s " << planned.transit_speed_m_s
          << " m/s), as the dose a sprayer puts down and each sortie's battery depend on them; "
             "re-plan with --set "
          << (spray_given ? "uav.spray_speed_m_s=" : "uav.transit_speed_m_s=")
          << (spray_given ? given.speed_m_s : given.transit_speed_m_s);
  return message.str();
}

std::string footprintLine(const geo::SprayFootprint& f) {
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "spray footprint of the missions: " << f.target_ha
       << " ha to spray (the task cells" << (f.cut_to_boundary ? " inside the field boundary" : "")
       << "), " << 100.0 * f.unsprayed_share << " % left dry, " << 100.0 * f.twice_share
       << " % sprayed twice or more (headland turns, bends), " << std::setprecision(3)
       << f.outside_ha << " ha sprayed outside";
  return line.str();
}

}  // namespace hcpp::cli
