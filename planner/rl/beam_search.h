#pragma once
// Q-guided beam search at plan time (`hcpp plan --search beam:W`): instead of following the greedy
// move only, keep the W partial flights whose reward so far plus the model's Q-value of the next
// move is highest, expand each by its valid moves in the real environment, and return the best
// finished flight. Deterministic (ties go to the earlier beam entry and the lower move index).
// No torch here: the agent's Q-values come through its plain interface.
#include <functional>
#include <string>

#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"

namespace hcpp::planner::rl {

struct BeamSearchStats {
  int depth = 0;      // decisions of the deepest flight kept
  long expanded = 0;  // children flown in the environment
  long duplicates = 0;  // children dropped because an earlier one had reached the same state
};

// True when flight `a` is better than flight `b`: complete before incomplete, then fewer moves,
// then less energy; among incomplete ones more cells covered, then fewer moves.
bool betterFlight(const Environment& a, const Environment& b);

// Searches from `start` (usually a freshly reset environment) and returns the best flight found.
// A child that reaches a state an earlier child already reached (same cell, coverage, battery,
// payload and heading) is dropped, so the search cannot circle. `width` >= 1; width 1 is the
// greedy policy without its loop cut-off. `progress` gets a note at most once a second.
Environment beamSearch(const Environment& start, const ObservationBuilder& builder,
                       const Agent& agent, double tau, int width, const StopCondition& stop,
                       BeamSearchStats* stats = nullptr,
                       const std::function<void(const std::string&)>& progress = {});

}  // namespace hcpp::planner::rl
