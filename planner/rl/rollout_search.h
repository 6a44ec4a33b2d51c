#pragma once
// Rollout search at plan time (`hcpp plan --search rollout:K`): the learned flight improved by a
// one-move look-ahead that uses the flight itself as the base policy (Bertsekas' rollout
// algorithm, in its "fortified" form, so the result is never worse than the base flight). At
// every decision the K moves of highest Q are each flown in the real environment and the base
// flight finishes each; the best finished flight found so far is kept and its next decision is
// the one flown. Deterministic. Where beam search ranks partial flights by the model's Q-values,
// this ranks them by where the policy actually ends up, so it can overrule a Q-value the policy
// gets wrong. It costs K base flights per decision: on the maps the model was trained for,
// seconds. No torch here.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/hierarchical.h"

namespace hcpp::planner::rl {

// Flies `env` from its current state to the end (or as far as it gets) with the learned policy,
// appending to `sources` who flew each new step (hierarchical.h's StepSource).
using BaseFlight = std::function<void(Environment&, std::vector<StepSource>& sources)>;

struct RolloutSearchResult {
  std::unique_ptr<Environment> flight;  // an Environment holds its map by reference: no assignment
  std::vector<StepSource> sources;      // per step of flight's trajectory; a tried move is Policy
};

struct RolloutSearchStats {
  int decisions = 0;     // decisions of the flight returned
  long rollouts = 0;     // base flights flown from a tried move
  int improvements = 0;  // times a tried move led to a better flight than the best one so far
};

// Searches from `start` (a freshly reset, recording environment) and returns the best flight:
// the base flight from `start`, or one that differs from it in moves tried along the way.
// `candidates` >= 1 is K. `progress` gets a note at most once a second (planner/progress_note.h).
RolloutSearchResult rolloutSearch(const Environment& start, const ObservationBuilder& builder,
                                  const Agent& agent, double tau, int candidates,
                                  const BaseFlight& base, const StopCondition& stop,
                                  RolloutSearchStats* stats = nullptr,
                                  const std::function<void(const std::string&)>& progress = {});

}  // namespace hcpp::planner::rl
