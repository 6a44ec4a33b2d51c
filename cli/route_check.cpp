#include "cli/route_check.h"

#include <nlohmann/json.hpp>

#include "grid/errors.h"
#include "grid/settings_registry.h"

namespace hcpp::cli {

planner::PlannerSettings routePlannerSettings(const grid::Route& route,
                                              const std::string& route_source) {
  planner::PlannerSettings settings;
  grid::SettingsRegistry registry;
  planner::registerPlannerSettings(registry, settings);
  // The sections come from the registry itself, so a section added to the planner settings is
  // replayed without a change here.
  const nlohmann::json known = registry.toJson();
  nlohmann::json planner_settings = nlohmann::json::object();
  for (auto it = known.begin(); it != known.end(); ++it) {
    if (route.settings.contains(it.key())) planner_settings[it.key()] = route.settings[it.key()];
  }
  registry.applyJson(planner_settings, route_source + " (settings)");
  return settings;
}

planner::ValidationReport validateRouteAsPlanned(const grid::TaskMap& map, const grid::Route& route,
                                                 const std::string& route_source) {
  const planner::PlannerSettings settings = routePlannerSettings(route, route_source);
  try {
    return planner::validateRoute(map, route, settings);
  } catch (const InputError& e) {
    // Recorded settings no flight can have (a dose larger than the tank; found by fuzzing the
    // route reader): the energy model names the setting, this names the file it came from.
    throw InputError(route_source + " (settings): " + e.what());
  } catch (const PlanningError& e) {
    throw InputError(route_source + " (settings): " + e.what());
  }
}

std::string replayFailureMessage(const planner::ValidationReport& report,
                                 const std::string& route_source) {
  const std::size_t n = report.problems.size();
  return route_source + ": the route does not replay on its map (" + std::to_string(n) +
         (n == 1 ? " problem" : " problems") +
         (n > 0 ? ", first: " + report.problems.front() : std::string()) + "); re-plan it";
}

}  // namespace hcpp::cli
