#pragma once
// Shared by the classical planners: fly an environment to a sequence of target cells along A*
// paths, letting the environment's auto recharge insert station trips, and turn the flight into
// a PlanResult. Planners differ only in the order they choose.
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "planner/environment.h"
#include "planner/grid_paths.h"
#include "planner/planner.h"
#include "planner/station_hops.h"

namespace hcpp::planner {

// Flies `env` to `target` along A* paths, stopping early once the target is covered on the way
// and re-planning after any station trip. With `hops`, a target only another station's sorties
// reach is flown to via the stations StationHops names (home first when in the air). Every move
// goes through env.step and, when `issued` is given, is appended to it, so replaying `issued`
// from the same start flies the same route. False when the episode ended or `stop` fired.
bool flyToTarget(Environment& env, PathFinder& paths, StationHops* hops, grid::Cell target,
                 const std::function<bool()>& stop, std::vector<grid::Move>* issued = nullptr);

// The route flown in `env` as a planner's result: its status from the route's (Failed when the
// UAV was stranded), the problem's seed and map, and the planning time since `started`.
// `stopped`: planning was cut short by the stop condition, which the message then says.
PlanResult planResultOf(const Environment& env, const std::string& planner_name,
                        const PlanningProblem& problem,
                        std::chrono::steady_clock::time_point started, bool stopped);

class RouteExecutor {
 public:
  RouteExecutor(const PlanningProblem& problem, const StopCondition& stop);

  Environment& env() { return env_; }
  PathFinder& paths() { return paths_; }
  StationHops& hops() { return hops_; }

  // Flies to `target` (stopping early once it is covered on the way), re-planning after any
  // station trip. Returns false when the episode ended or planning must stop.
  bool flyTo(grid::Cell target);
  bool finished() const { return env_.done() || stopped_; }

  // Keeps choosing `next()` (the next target, or nullopt when the planner has none) and flying
  // there until the environment completes or stops.
  void run(const std::function<std::optional<grid::Cell>()>& next);

  PlanResult result(const std::string& planner_name);

 private:
  const PlanningProblem& problem_;
  const StopCondition& stop_;
  Environment env_;
  PathFinder paths_;
  StationHops hops_;
  bool stopped_ = false;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace hcpp::planner
