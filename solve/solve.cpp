#include "solve/solve.h"

#include <filesystem>
#include <memory>
#include <string>

#include "grid/checksum.h"
#include "grid/errors.h"
#include "planner/load_search.h"
#include "planner/rl/learned_planner.h"
#include "planner/validator.h"

namespace hcpp::solve {

namespace {

// Routes at least this long get progress notes for their validation and writing (about 3 s).
constexpr std::size_t kNoteRouteSteps = 500000;

}  // namespace

void registerAllPlanners() {
  planner::rl::registerLearnedPlanners();
}

std::string mapPathSeenFromRoute(const std::string& map_path, const std::string& route_path) {
  namespace fs = std::filesystem;
  // A map named by an absolute path stays so: the route then finds it wherever it is copied.
  if (fs::path(map_path).is_absolute()) return map_path;
  // Relative to where the route really is (symlinks followed, as the system follows them when
  // it resolves the ".." of the result).
  std::error_code ec;
  const fs::path map = fs::weakly_canonical(fs::absolute(map_path, ec), ec);
  if (ec) return map_path;
  const fs::path folder = fs::weakly_canonical(fs::absolute(route_path, ec), ec).parent_path();
  if (ec) return map.string();
  const fs::path relative = map.lexically_relative(folder);
  return relative.empty() ? map.string() : relative.string();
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
  // The settings the route is replayed with: the request's, with the load the search chose.
  planner::PlannerSettings flown = request.settings;
  if (request.settings.uav.auto_load) {
    planner::LoadSearchResult searched =
        planner::planWithBestLoad(*chosen, problem, stop, request.progress);
    solved.plan = std::move(searched.plan);
    flown.uav.load_l = searched.load_l;
  } else {
    solved.plan = chosen->plan(problem, stop);
  }
  if (stop.cancelled()) {
    solved.interrupted = true;
    solved.plan = planner::PlanResult();
    return solved;
  }
  grid::Route& route = solved.plan.route;
  route.settings = request.settings_tree;
  if (!request.options.model_path.empty()) {
    // Seen from the route, like the map, so a folder holding both can be moved.
    route.model_path = request.route_path.empty()
                           ? request.options.model_path
                           : mapPathSeenFromRoute(request.options.model_path, request.route_path);
    route.model_fingerprint = grid::fileFingerprint(request.options.model_path);
  }
  if (!request.route_path.empty() && !request.map_path.empty()) {
    route.map_path = mapPathSeenFromRoute(request.map_path, request.route_path);
  }
  if (request.settings.uav.auto_load) route.settings["uav"]["load_l"] = flown.uav.load_l;
  // Replaying and writing a field-scale route takes seconds to a minute after the planner's
  // last note (13.5 M steps: about a minute), so say what is going on.
  const bool long_route = request.progress && route.steps.size() >= kNoteRouteSteps;
  if (long_route) {
    request.progress("validating the route (" + std::to_string(route.steps.size()) + " steps)");
  }
  const planner::ValidationReport report = planner::validateRoute(*request.map, route, flown);
  if (!report.ok()) {
    throw PlanningError(request.algorithm + " on " + request.map_path +
                        " produced an invalid route: " + report.problems.front());
  }
  if (!request.route_path.empty()) {
    if (long_route) request.progress("writing " + request.route_path);
    grid::writeRouteFile(request.route_path, route);
  }
  return solved;
}

nlohmann::json solveSignature(const SolveRequest& request) {
  nlohmann::json signature = {{"algorithm", request.algorithm},
                              {"seed", request.seed},
                              {"map", grid::taskMapChecksum(*request.map)},
                              {"settings", request.settings_tree},
                              {"model", request.options.model_path},
                              {"search", request.options.beam_width},
                              {"repair", request.options.repair}};
  // Only when set, so the signatures of earlier runs without it stay what they were.
  if (request.options.rollout_candidates > 0) {
    signature["rollout"] = request.options.rollout_candidates;
  }
  return signature;
}

ResumeKey resumeKey(const SolveRequest& request, const std::string& init_model) {
  ResumeKey key{solveSignature(request), {request.options.model_path}};
  if (!init_model.empty()) {
    key.signature["init"] = init_model;
    key.inputs.push_back(init_model);
  }
  return key;
}

bool routeAccepted(const grid::Route& route, bool allow_incomplete) {
  return route.status == grid::RouteStatus::Complete || allow_incomplete;
}

}  // namespace hcpp::solve
