#include "solve/solve.h"

#include <memory>

#include "grid/errors.h"
#include "planner/rl/learned_planner.h"
#include "planner/validator.h"

namespace hcpp::solve {

void registerAllPlanners() {
  planner::rl::registerLearnedPlanners();
}

SolveResult solve(const SolveRequest& request, const planner::StopCondition& stop) {
  registerAllPlanners();
  const std::unique_ptr<planner::Planner> chosen =
      planner::makePlanner(request.algorithm, request.options);
  planner::PlanningProblem problem;
  problem.map = request.map;
  problem.settings = request.settings;
  problem.seed = request.seed;
  problem.map_path = request.map_path;
  problem.progress = request.progress;
  SolveResult solved;
  solved.plan = chosen->plan(problem, stop);
  if (stop.cancelled()) {
    solved.interrupted = true;
    solved.plan = planner::PlanResult();
    return solved;
  }
  grid::Route& route = solved.plan.route;
  route.settings = request.settings_tree;
  const planner::ValidationReport report =
      planner::validateRoute(*request.map, route, request.settings);
  if (!report.ok()) {
    throw PlanningError(request.algorithm + " on " + request.map_path +
                        " produced an invalid route: " + report.problems.front());
  }
  if (!request.route_path.empty()) grid::writeRouteFile(request.route_path, route);
  return solved;
}

nlohmann::json solveSignature(const SolveRequest& request) {
  return {{"algorithm", request.algorithm},
          {"seed", request.seed},
          {"map", grid::taskMapChecksum(*request.map)},
          {"settings", request.settings_tree},
          {"model", request.options.model_path},
          {"search", request.options.beam_width},
          {"repair", request.options.repair}};
}

bool routeAccepted(const grid::Route& route, bool allow_incomplete) {
  return route.status == grid::RouteStatus::Complete || allow_incomplete;
}

}  // namespace hcpp::solve
