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

// A planner's route from the episode's start: the moves, and (for a whole planned route) the
// cell each step enters, which the replay checks it follows. tsp's issued moves need no check.
struct DemoRoute {
  std::vector<grid::Cell> cells;
  std::vector<int> moves;
};

DemoRoute demoRoute(const DemoSource& source, const std::string& planner) {
  DemoRoute route;
  if (planner == "tsp") {
    Environment tour(*source.map, source.settings, source.seed);
    tour.reset(source.seed);
    std::vector<grid::Move> issued;
    repairWithTsp(tour, StopCondition(), &issued);
    for (grid::Move m : issued) route.moves.push_back(static_cast<int>(m));
    return route;  // replayed move by move, no cells to check
  }
  PlanningProblem problem;
  problem.map = source.map;
  problem.settings = source.settings;
  problem.seed = source.seed;
  const PlanResult planned = makePlanner(planner)->plan(problem, StopCondition());
  for (const grid::RouteStep& step : planned.route.steps) {
    route.cells.push_back(step.cell);
    route.moves.push_back(static_cast<int>(step.move));
  }
  return route;
}

}  // namespace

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
    frames += static_cast<int>(tours[s].moves.size()) + 1;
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
    const DemoRoute& tour = tours[s];
    const bool checked = !tour.cells.empty();
    const std::vector<grid::RouteStep>& flown = env.trajectory();
    std::size_t followed = 0;
    for (std::size_t i = 0; i < tour.moves.size() && !env.done(); ++i) {
      if (checked && i < flown.size()) continue;  // the environment flew this step: a station trip
      const grid::Move move = static_cast<grid::Move>(tour.moves[i]);
      const StepResult r = env.step(move);
      if (checked) {
        const std::size_t end = std::min(flown.size(), tour.cells.size());
        std::size_t same = i;
        while (same < end && flown[same].cell == tour.cells[same]) ++same;
        if (same < flown.size()) break;  // off the route: the rest would not be its moves
        followed = same;
      } else {
        followed = i + 1;
      }
      observe();
      const std::int64_t next = demos->addFrame(frame, false);
      pending.push_back({current, static_cast<int>(move), r.reward * t.reward_scale});
      ready.clear();
      takeReadyTransitions(pending, next, t.n_step, t.gamma, r.done,
                           r.done && isTerminal(r.termination), ready);
      for (const Transition& one : ready) demos->addTransition(one);
      current = next;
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
