#pragma once
// The one pipeline that solves a planning problem, shared by hcpp plan, run, compare and
// sensitivity: the planner from the registry (planner::makePlanner, learned planners included)
// -> plan -> the settings tree recorded in the route -> the route replayed by the validator ->
// route.json. Library code: it throws and never prints.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/planner.h"
#include "planner/settings.h"

namespace hcpp::solve {

struct SolveRequest {
  const grid::TaskMap* map = nullptr;  // validated (TaskMap::validate)
  // As it opens from the current folder. The route file names it relative to its own folder
  // (mapPathSeenFromRoute), so that a folder holding both can be moved.
  std::string map_path;
  std::string algorithm;               // a registered planner (planner::plannerNames())
  planner::PlannerOptions options;     // learned planners: model, search, repair, device
  planner::PlannerSettings settings;
  nlohmann::json settings_tree = nlohmann::json::object();  // the whole tree: route.settings
  std::uint64_t seed = 0;
  std::string route_path;  // written atomically once the route replays; "" = none
  // One-line notes from planners that take long (PlanningProblem::progress).
  std::function<void(const std::string&)> progress;
};

// How a route file at `route_path` names its task map `map_path` (both as they open from the
// current folder): an absolute path as it is, a relative one relative to the route's folder
// (symlinks resolved), so that a folder holding both can move.
std::string mapPathSeenFromRoute(const std::string& map_path, const std::string& route_path);

struct SolveResult {
  // The stop's flag was raised (Ctrl-C): a route cut short is no result, so `plan` is empty and
  // nothing was written. A deadline that passes is not this: that route is planned and written.
  bool interrupted = false;
  planner::PlanResult plan;  // the validated route, its settings recorded
};

// Adds the learned planners to the registry (idempotent); solve() does it too. For commands that
// list or check planner names before solving.
void registerAllPlanners();

// Runs the pipeline. Throws InputError for an unknown planner, options it does not take or a
// missing model (planner::makePlanner), PlanningError naming the algorithm and map when the route
// does not replay, and whatever the planner or the route writer throws.
SolveResult solve(const SolveRequest& request, const planner::StopCondition& stop);

// Everything a solve's route depends on besides the planner's code: algorithm, seed, the map's
// checksum, the settings tree and the planner options. The signature of the resume rule
// (resume_book.h) for a stage that solves.
nlohmann::json solveSignature(const SolveRequest& request);

// The resume rule's key for a solve that may be trained first (compare, sensitivity): the
// solve's signature plus the model the training starts from (`init_model`; "" for none), and
// the files an earlier run must not be older than (the model the solve reads, that start).
struct ResumeKey {
  nlohmann::json signature;
  std::vector<std::string> inputs;
};
ResumeKey resumeKey(const SolveRequest& request, const std::string& init_model);

// The one acceptance rule of plan and run: a route is the job's result when it is complete, or
// when the user allowed an incomplete one (--allow-incomplete). Otherwise the command exits 3
// (planning failed). Decided on the route as written, so a resumed run decides the same way.
bool routeAccepted(const grid::Route& route, bool allow_incomplete);

}  // namespace hcpp::solve
