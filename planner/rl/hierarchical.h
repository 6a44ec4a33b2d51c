#pragma once
// Hierarchical planning with a general model: the paper's framework (Fu et al. 2025) at field
// scale. Per priority level, the level's cells are cut into windows of hierarchy.window cells a
// side, the windows are ordered by a classical tour over them (nearest neighbour + 2-opt/Or-opt
// from where the UAV is), A* flies to each window, the learned policy covers it (its observation
// focused on the window, observation.h's ObservationFocus). Where the policy circles or goes
// too long without spraying, A* takes it to the window's nearest open cell (a nudge) and it goes
// on; a window that needs too many nudges is finished by tsp. No torch here.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"

namespace hcpp::planner::rl {

// Which part of the planner flew a step: the policy, A* (transits to windows and nudges), tsp
// (windows the policy could not finish), or the environment's automatic flight to a station
// when the battery or tank ran low (every planner's route has those).
enum class StepSource : std::uint8_t { Policy = 0, Transit = 1, Fallback = 2, Station = 3 };
inline constexpr int kStepSources = 4;

struct HierarchicalOutcome {
  int windows = 0;
  int fallback_windows = 0;  // windows tsp finished after the policy stalled in them
  int nudges = 0;            // A* hops to a window's nearest open cell when the policy stalled
  int station_returns = 0;   // A* steps from a station back to work: the second leg of a sortie
                             // break (and the first take-off), which no coverage policy flies
  bool stopped = false;      // the stop condition fired
  std::vector<StepSource> sources;  // per step of env.trajectory()
};

// Plan-time costs the policy's move is charged on top of its Q-values (hierarchy.turn_penalty,
// hierarchy.repeat_penalty). The paper's reward does not price turns, and a young policy
// underrates what a move over sprayed crop costs; a UAV pays for both in time and energy.
struct MovePenalties {
  double turn = 0;    // per 180 degrees of heading change
  double repeat = 0;  // for entering a cell already sprayed
  double pass = 0;    // for any move but straight on while the cell ahead is still to spray
};

// The move of highest q[a] - turn cost - repeat cost - pass cost among those set in
// `valid_mask` (all when 0). `heading` is the last move flown (-1 after a take-off: no turn to
// pay); bit a of `sprayed_mask` says move a enters a sprayed cell; `open_ahead` says the cell
// straight ahead is an open cell of the window.
int penalisedMove(const std::vector<float>& q, std::uint8_t valid_mask, int heading,
                  std::uint8_t sprayed_mask, const MovePenalties& penalties,
                  bool open_ahead = false);

// How a general model trained for maps up to `max_side` cells a side flies `map`: on a larger
// map, windows of settings.window cells with A* transits; on one it was trained for, the whole
// level is the window, as in training, and A* only nudges. The one rule for `hcpp plan` and for
// a fine-tune's evaluations, so the two fly the same route.
struct HierarchyPlan {
  HierarchySettings settings;
  bool transits = false;
};
HierarchyPlan hierarchyPlanFor(const grid::TaskMap& map, int max_side,
                               const HierarchySettings& settings);

// Flies `env` from its current state until every reachable task cell is covered, the episode
// ends, or `stop` fires. `builder` must be in mode general. With `transits`, A* flies to a
// window whenever its nearest open cell is beyond settings.policy_reach radii of the policy's
// crop; without (a map the model was trained for, one window per level), the policy flies there
// itself, as in training, and A* only nudges it where it stalls.
HierarchicalOutcome flyHierarchically(Environment& env, const ObservationBuilder& builder,
                                      const Agent& agent, double tau,
                                      const HierarchySettings& settings, bool transits,
                                      const StopCondition& stop,
                                      const std::function<void(const std::string&)>& progress = {});

}  // namespace hcpp::planner::rl
