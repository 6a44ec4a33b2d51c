#pragma once
#include <iosfwd>
#include <string>

#include "geo/export.h"
#include "grid/route.h"
#include "grid/settings_registry.h"
#include "grid/task_map.h"
#include "planner/settings.h"

namespace hcpp::cli {

// The metrics block `hcpp plan` and `hcpp info ROUTE` print.
void printRouteMetrics(std::ostream& out, const grid::Route& route);

// "the route is incomplete: <why>; no mission is written" for a route that is not complete:
// the one-line reason plan, run and export give before exiting with kExitPlanning.
std::string incompleteRouteMessage(const grid::Route& route);

// One line on what the missions' sprayer puts down against the field: "spray footprint of the
// missions: 145.05 ha to spray (the task cells), 0.76 % left dry, 4.37 % sprayed twice or more
// (headland turns, bends), 0.007 ha sprayed outside".
std::string footprintLine(const geo::SprayFootprint& footprint);

// A hint for a route flown with full tanks whose sorties the battery ends with much of the tank
// left (median landing load above a quarter of the tank): uav.auto_load would search a lighter
// load. "" when it does not apply (paper units, a load given or searched, few sorties).
std::string partialLoadHint(const grid::Route& route, const planner::PlannerSettings& settings);

// Why no mission is written where the cells are not the swath's width (`swath_warning`, from
// planner::swathMismatchWarning): passes one cell apart would over- or under-spray, and the
// litres the route counts would not be what the sprayer uses.
std::string missionSwathRefusal(const std::string& swath_warning);

// The warning beside missions of a route in the paper's units (--preset paper): its cells are not
// a sprayer's swath, so those missions reproduce the paper's route, not a spray job.
std::string paperUnitsMissionWarning(const grid::TaskMap& map);

// "load 29.0 L before every sortie, the first too" for a route planned with a uav.load_l (or
// one uav.auto_load chose); "" for full tanks and the paper's units.
std::string routeLoadNote(const grid::Route& route, const planner::PlannerSettings& planned);

// A mission altitude no spray job flies at (below 1.5 m the UAV is in the crop; above 30 m the
// spray drifts off the swath, and most countries cap small UAVs near 120 m): the warning beside
// such missions, or "".
std::string missionAltitudeWarning(const geo::ExportSettings& settings);

// Why missions of a physical route cannot fly other speeds than it was planned with: the dose a
// fixed-flow sprayer puts down and the battery each sortie uses both depend on them. `given` is
// what --speed, --set export.speed_m_s or export.transit_speed_m_s asked for, `registry` says
// which of them were given (a value equal to the default given on purpose counts); "" when they
// ask for nothing or for the planned speeds.
std::string plannedSpeedsRefusal(const geo::ExportSettings& given,
                                 const planner::UavSettings& planned,
                                 const grid::SettingsRegistry& registry);

}  // namespace hcpp::cli
