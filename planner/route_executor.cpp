#include "planner/route_executor.h"

namespace hcpp::planner {

const char* planStatusName(PlanStatus s) {
  static const char* kNames[] = {"complete", "incomplete", "failed"};
  return kNames[static_cast<int>(s)];
}

RouteExecutor::RouteExecutor(const PlanningProblem& problem, const StopCondition& stop)
    : problem_(problem),
      stop_(stop),
      env_(*problem.map, problem.settings, problem.seed),
      paths_(*problem.map),
      started_(std::chrono::steady_clock::now()) {}

bool RouteExecutor::flyTo(grid::Cell target) {
  while (!env_.done() && env_.position() != target) {
    if (stop_.shouldStop()) {
      stopped_ = true;
      return false;
    }
    const std::vector<grid::Move> path = paths_.shortestPath(env_.position(), target);
    for (grid::Move m : path) {
      const grid::Cell expected = grid::step(env_.position(), m);
      env_.step(m);
      if (env_.done()) return false;
      if (env_.position() != expected) break;  // a station trip intervened: re-plan from here
      if (env_.map().isTask(target) && env_.isCovered(target)) return true;
    }
    if (env_.map().isTask(target) && env_.isCovered(target)) return true;
  }
  return !env_.done();
}

void RouteExecutor::run(const std::function<std::optional<grid::Cell>()>& next) {
  while (!finished()) {
    const std::optional<grid::Cell> target = next();
    if (!target) break;
    flyTo(*target);
  }
}

PlanResult planResultOf(const Environment& env, const std::string& planner_name,
                        const PlanningProblem& problem,
                        std::chrono::steady_clock::time_point started, bool stopped) {
  PlanResult result;
  result.route = env.toRoute(planner_name);
  result.route.seed = problem.seed;
  result.route.map_path = problem.map_path;
  result.route.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  switch (result.route.status) {
    case grid::RouteStatus::Complete:
      result.status = PlanStatus::Complete;
      break;
    case grid::RouteStatus::Incomplete:
      result.status = PlanStatus::Incomplete;
      if (stopped) {
        result.route.status_message =
            "the time limit or Ctrl-C stopped planning: " + result.route.status_message;
      }
      break;
    case grid::RouteStatus::Crashed:
      result.status = PlanStatus::Failed;
      break;
  }
  if (env.termination() == Termination::Stranded) {
    result.status = PlanStatus::Failed;
    result.route.status_message =
        "stranded: a full battery cannot reach the remaining cells and return to a station; "
        "raise energy.battery_capacity or add a station";
  }
  result.message = result.route.status_message;
  return result;
}

PlanResult RouteExecutor::result(const std::string& planner_name) {
  return planResultOf(env_, planner_name, problem_, started_, stopped_);
}

}  // namespace hcpp::planner
