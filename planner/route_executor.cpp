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
      hops_(env_),
      started_(std::chrono::steady_clock::now()) {}

namespace {

// Flies `moves` from the UAV's position; false when the episode ended or a station trip
// intervened (the UAV is not where the moves lead).
bool flyMoves(Environment& env, const std::vector<grid::Move>& moves, grid::Cell target,
              std::vector<grid::Move>* issued) {
  for (grid::Move m : moves) {
    const grid::Cell expected = grid::step(env.position(), m);
    if (issued) issued->push_back(m);
    env.step(m);
    if (env.done() || env.position() != expected) return false;
    if (env.isCovered(target)) return false;
  }
  return true;
}

}  // namespace

bool flyToTarget(Environment& env, PathFinder& paths, StationHops* hops, grid::Cell target,
                 const std::function<bool()>& stop, std::vector<grid::Move>* issued) {
  // Hop chains are retried after a diverted leg, but not for ever: then the direct flight is
  // left to the environment, whose step limits end a flight that cannot get anywhere.
  int chains_left = 3;
  while (!env.done() && env.position() != target) {
    if (stop && stop()) return false;
    if (env.isCovered(target)) return true;
    std::vector<grid::Move> path = paths.shortestPath(env.position(), target);
    if (path.empty()) return false;
    if (hops && chains_left > 0) {
      const std::vector<grid::Cell> chain = hops->before(target, path);
      if (!chain.empty()) {
        --chains_left;
        if (!env.map().isStation(env.position())) {
          if (!flyMoves(env, env.returnPath(env.position()), target, issued)) continue;
        }
        for (grid::Cell station : chain) {
          if (!flyMoves(env, paths.shortestPath(env.position(), station), target, issued)) break;
        }
        continue;
      }
    }
    flyMoves(env, path, target, issued);
  }
  return !env.done();
}

bool RouteExecutor::flyTo(grid::Cell target) {
  const bool flying =
      flyToTarget(env_, paths_, &hops_, target, [this] { return stop_.shouldStop(); });
  if (stop_.shouldStop()) stopped_ = true;
  return flying && !stopped_;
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
