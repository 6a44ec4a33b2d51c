#pragma once
// One interface for every planner (OMPL-style): plan(problem, stop condition) -> result with a
// status. Planners register by name so the CLI, the conformance tests and the benchmark harness
// can run all of them on the same problem.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/settings.h"

namespace hcpp::planner {

struct PlanningProblem {
  const grid::TaskMap* map = nullptr;
  PlannerSettings settings;
  std::uint64_t seed = 0;
  std::string map_path;  // recorded in the route
  // Optional: one-line progress notes from planners that can take long (swath calls it at most
  // about once a second, and not in the first second); the CLI prints them on stderr.
  std::function<void(const std::string&)> progress;
};

// Planning stops early when the deadline passes or the flag is raised (Ctrl-C).
class StopCondition {
 public:
  StopCondition() = default;
  explicit StopCondition(std::chrono::steady_clock::duration budget,
                         const std::atomic<bool>* cancel = nullptr)
      : deadline_(std::chrono::steady_clock::now() + budget), has_deadline_(true), cancel_(cancel) {}
  explicit StopCondition(const std::atomic<bool>* cancel) : cancel_(cancel) {}
  // The flag was raised (Ctrl-C), as opposed to the deadline passing.
  bool cancelled() const { return cancel_ && cancel_->load(); }
  bool shouldStop() const {
    return (cancel_ && cancel_->load()) ||
           (has_deadline_ && std::chrono::steady_clock::now() >= deadline_);
  }

 private:
  std::chrono::steady_clock::time_point deadline_{};
  bool has_deadline_ = false;
  const std::atomic<bool>* cancel_ = nullptr;
};

enum class PlanStatus {
  Complete,    // every task cell covered by a valid route
  Incomplete,  // a valid route that leaves cells uncovered (walled off, stalled, stopped early)
  Failed,      // no flyable route (crash, stranded)
};
const char* planStatusName(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::Failed;
  grid::Route route;
  std::string message;
  // Planners that fly several variants of a map and keep one (swath): the settings that make
  // the kept route in a single plan. A search that plans the same map many times (the load
  // search) plans its probes with these.
  std::optional<PlannerSettings> kept_variant;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) = 0;
};

// How a planner is built: the settings of the learned planners (the classical ones take none).
// Planning settings proper (env, energy, uav, ...) travel with the problem.
struct PlannerOptions {
  std::string model_path;  // learned planners: the trained model (hcpp train); required
  int beam_width = 0;      // learned: > 0 adds a Q-guided beam search of this width
  int rollout_candidates = 0;  // learned: > 0 improves the flight by rollouts of this many moves
  bool repair = false;     // learned: finish an incomplete greedy route with tsp
  std::string device = "cpu";
  bool learnedOnly() const {
    return !model_path.empty() || beam_width > 0 || rollout_candidates > 0 || repair;
  }
};

// A learned planner's plan-time search (--search): none (greedy), a beam search of width W
// (beam:W) or a rollout search that tries the K best moves of every decision (rollout:K).
struct PlanSearch {
  int beam_width = 0;
  int rollout_candidates = 0;
  bool any() const { return beam_width > 0 || rollout_candidates > 0; }
};
// "greedy", "beam:W" (W 1..1024) or "rollout:K" (K 1..8). Throws InputError naming --search
// otherwise.
PlanSearch parseSearch(const std::string& text);

// The planner registry, the one way to build a planner. The classical planners ("astar", "ga",
// "tsp", "swath") are always there; other libraries (planner/rl/) add theirs with
// registerPlanner, so this module needs no link to them.
using PlannerFactory = std::function<std::unique_ptr<Planner>(const PlannerOptions&)>;
// Replaces a same name. `learned`: the planner plans with a trained model (PlannerOptions).
void registerPlanner(const std::string& name, PlannerFactory factory, bool learned = false);
// Registered names in registration order, the classical planners first.
std::vector<std::string> plannerNames();
// A registered planner that plans with a trained model (false for unknown names).
bool isLearnedPlanner(const std::string& name);
// Throws InputError naming the algorithm when it is unknown, when a classical planner is given a
// learned planner's options, or (from the learned factories) when the model is missing.
std::unique_ptr<Planner> makePlanner(const std::string& name, const PlannerOptions& options = {});

}  // namespace hcpp::planner
