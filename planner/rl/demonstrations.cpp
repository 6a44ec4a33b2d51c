#include "planner/rl/demonstrations.h"

#include <algorithm>
#include <deque>
#include <string>

#include "grid/errors.h"
#include "grid/route.h"
#include "planner/environment.h"
#include "planner/rl/rollout.h"

namespace hcpp::planner::rl {

namespace {

// A planner's route from the episode's start: tsp's tour as the moves it issued, or another
// planner's whole route, replayed by replayRoute.
struct DemoRoute {
  std::vector<grid::Move> issued;
  std::vector<grid::RouteStep> steps;
};

DemoRoute demoRoute(const DemoSource& source, const std::string& planner) {
  DemoRoute route;
  if (planner == "tsp") {
    Environment tour(*source.map, source.settings, source.seed);
    tour.reset(source.seed);
    repairWithTsp(tour, StopCondition(), &route.issued);
    return route;
  }
  PlanningProblem problem;
  problem.map = source.map;
  problem.settings = source.settings;
  problem.seed = source.seed;
  route.steps = makePlanner(planner)->plan(problem, StopCondition()).route.steps;
  return route;
}

}  // namespace

std::size_t replayRoute(Environment& env, const std::vector<grid::RouteStep>& route,
                        const std::function<void(grid::Move, const StepResult&)>& on_step) {
  const std::vector<grid::RouteStep>& flown = env.trajectory();
  const std::size_t start = flown.size();
  std::size_t followed = 0;
  for (std::size_t i = 0; i < route.size() && !env.done(); ++i) {
    if (start + i < flown.size()) continue;  // the environment flew this step: a station trip
    const StepResult result = env.step(route[i].move);
    std::size_t same = i;
    while (start + same < flown.size() && same < route.size() &&
           flown[start + same].cell == route[same].cell) {
      ++same;
    }
    if (start + same < flown.size()) break;  // off the route: the rest would not be its moves
    followed = same;
    on_step(route[i].move, result);
  }
  return followed;
}

std::unique_ptr<ReplayBuffer> demonstrations(const std::vector<DemoSource>& sources,
                                             const AgentSpec& spec,
                                             const ObservationSettings& observation,
                                             const StopCondition& stop,
                                             std::vector<std::size_t>* replayed) {
  const TrainingSettings& t = spec.training;
  std::vector<DemoRoute> tours(sources.size());
  int frames = 0;
  for (std::size_t s = 0; s < sources.size() && !stop.shouldStop(); ++s) {
    tours[s] = demoRoute(sources[s], t.demo_planner);
    frames += static_cast<int>(tours[s].issued.size() + tours[s].steps.size()) + 1;
  }
  auto demos = std::make_unique<ReplayBuffer>(spec.shape, std::max(1, frames), spec.frames());
  Observation obs;
  Frame frame;
  std::deque<PendingStep> pending;
  std::vector<Transition> ready;
  for (std::size_t s = 0; s < sources.size() && !stop.shouldStop(); ++s) {
    const ObservationBuilder builder(*sources[s].map, observation);
    Environment env(*sources[s].map, sources[s].settings, sources[s].seed);
    env.reset(sources[s].seed);
    const auto observe = [&] {
      builder.build(env, obs);
      quantise(obs, validMoveMask(env), frame);
    };
    observe();
    std::int64_t current = demos->addFrame(frame, true);
    pending.clear();
    const auto record = [&](grid::Move move, const StepResult& r) {
      observe();
      const std::int64_t next = demos->addFrame(frame, false);
      pending.push_back({current, static_cast<int>(move), r.reward * t.reward_scale});
      ready.clear();
      takeReadyTransitions(pending, next, t.n_step, t.gamma, r.done,
                           r.done && isTerminal(r.termination), ready);
      for (const Transition& one : ready) demos->addTransition(one);
      current = next;
    };
    std::size_t followed = 0;
    if (tours[s].steps.empty()) {
      for (std::size_t i = 0; i < tours[s].issued.size() && !env.done(); ++i, ++followed) {
        record(tours[s].issued[i], env.step(tours[s].issued[i]));
      }
    } else {
      followed = replayRoute(env, tours[s].steps, record);
    }
    if (replayed) replayed->push_back(followed);
  }
  if (demos->size() == 0 && !stop.shouldStop()) {
    throw PlanningError("training.demo_share: the " + t.demo_planner +
                        " planner found no move to demonstrate on this map");
  }
  return demos;
}

}  // namespace hcpp::planner::rl
