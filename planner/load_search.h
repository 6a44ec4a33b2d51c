#pragma once
// uav.auto_load: the litres loaded per sortie (uav.load_l) that give the shortest flight. On the
// physical UAV a full tank is most of the power, so where the battery ends a sortie before the
// tank a lighter load sprays more per sortie; too light a load and the tank ends them instead
// (docs/benchmarks.md, "Loading less than a tank"). No formula gives the best load, because it
// depends on how far each sortie flies out, so it is searched: the planner is run with a full
// tank and with lighter loads, and the fastest complete route is kept.
#include <functional>
#include <string>

#include "planner/planner.h"

namespace hcpp::planner {

struct LoadSearchResult {
  PlanResult plan;      // the fastest complete route found (the full tank's otherwise)
  double load_l = 0.0;  // the load it was planned with; 0 = a full tank
  int plans = 0;        // how many times the planner ran
};

// Plans `problem` with a full tank and then, when the settings are the physical UAV's
// (energy.units si) and more than one sortie is needed, with lighter loads between 30 % of
// uav.tank_l (or one cell's dose, if more) and 100 %, on a grid of tank_l / 40, by a
// golden-section search. Routes are ranked by the cells they leave uncovered, then by flight
// time (so a lighter load that reaches cells a full tank cannot is found too); ties keep the
// heavier load. Plans cut short by `stop` are not ranked; the search ends there and returns the
// best route so far, with planning_seconds covering the whole search. `note` (optional) gets one
// line per plan. Throws InputError when uav.load_l is set as well. Same problem, same result.
// Throws InputError when uav.auto_load is on and uav.load_l is set as well (the search chooses
// it); commands call it before any work.
void checkLoadSearchSettings(const UavSettings& uav);

LoadSearchResult planWithBestLoad(Planner& planner, const PlanningProblem& problem,
                                  const StopCondition& stop,
                                  const std::function<void(const std::string&)>& note = {});

}  // namespace hcpp::planner
