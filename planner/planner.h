#pragma once
// One interface for every planner (OMPL-style): plan(problem, stop condition) -> result with a
// status. Planners register by name so the CLI, the conformance tests and the benchmark harness
// can run all of them on the same problem.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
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
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) = 0;
};

// The planner registry. The classical planners ("astar", "ga", "tsp", "swath") are always there;
// other libraries (planner/rl/) add theirs with registerPlanner, so this module needs no link to
// them.
using PlannerFactory = std::function<std::unique_ptr<Planner>()>;
void registerPlanner(const std::string& name, PlannerFactory factory);  // replaces a same name
// Registered names in registration order, the classical planners first.
std::vector<std::string> plannerNames();
// Throws InputError naming the algorithm when it is unknown.
std::unique_ptr<Planner> makePlanner(const std::string& name);

}  // namespace hcpp::planner
