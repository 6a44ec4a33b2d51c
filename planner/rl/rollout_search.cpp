#include "planner/rl/rollout_search.h"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "planner/progress_note.h"
#include "planner/rl/beam_search.h"
#include "planner/rl/rollout.h"

namespace hcpp::planner::rl {

RolloutSearchResult rolloutSearch(const Environment& start, const ObservationBuilder& builder,
                                  const Agent& agent, double tau, int candidates,
                                  const BaseFlight& base, const StopCondition& stop,
                                  RolloutSearchStats* stats,
                                  const std::function<void(const std::string&)>& progress) {
  candidates = std::max(1, candidates);
  ProgressNote note(progress);
  RolloutSearchStats local;
  RolloutSearchResult best{std::make_unique<Environment>(start), {}};
  best.sources.assign(start.trajectory().size(), StepSource::Policy);
  base(*best.flight, best.sources);
  ++local.rollouts;

  // The flight being decided, one decision at a time; its frames feed the Q-values that pick
  // which moves are worth a base flight.
  Environment env = start;
  FrameHistory history(agent.spec().frames());
  Observation obs;
  Frame frame;
  StateBatch state;
  observe(builder, env, obs, frame);
  history.reset(frame);
  while (!env.done() && !stop.shouldStop()) {
    const std::size_t t = env.decisions().size();
    // The best flight is env's decisions so far and then its own; past its last decision (a
    // base flight that ended without the environment ending it) there is nothing to follow.
    if (t >= best.flight->decisions().size()) break;
    history.toState(state);
    const std::vector<float> q = agent.qValues(state, tau);
    std::vector<int> moves;
    for (int a = 0; a < kActions; ++a) {
      if ((frame.valid_mask >> a) & 1) moves.push_back(a);
    }
    std::stable_sort(moves.begin(), moves.end(), [&](int x, int y) { return q[x] > q[y]; });
    const int followed = grid::moveIndex(best.flight->decisions()[t]);
    const std::size_t prefix = env.trajectory().size();
    int tried = 0;
    for (int a : moves) {
      if (tried >= candidates || stop.shouldStop()) break;
      ++tried;
      if (a == followed) continue;  // its finish is the best flight already
      RolloutSearchResult child{std::make_unique<Environment>(env),
                                {best.sources.begin(), best.sources.begin() + prefix}};
      Environment& flight = *child.flight;
      flight.step(static_cast<grid::Move>(a));
      for (std::size_t i = prefix; i < flight.trajectory().size(); ++i) {
        child.sources.push_back(flight.trajectory()[i].to_station ? StepSource::Station
                                                                  : StepSource::Policy);
      }
      if (!flight.done()) base(flight, child.sources);
      ++local.rollouts;
      if (betterFlight(flight, *best.flight)) {
        best = std::move(child);
        ++local.improvements;
      }
    }
    env.step(best.flight->decisions()[t]);
    note.note([&] {
      return "rollout search: " + std::to_string(t + 1) + " of the best flight's " +
             std::to_string(best.flight->decisions().size()) + " decisions searched, " +
             std::to_string(local.rollouts) + " policy flights";
    });
    observe(builder, env, obs, frame);
    history.push(frame);
  }
  local.decisions = static_cast<int>(best.flight->decisions().size());
  if (stats) *stats = local;
  return best;
}

}  // namespace hcpp::planner::rl
