#include "planner/rl/rollout.h"

#include <unordered_map>

#include "planner/grid_paths.h"
#include "planner/route_executor.h"
#include "planner/visit_order.h"

namespace hcpp::planner::rl {

bool isTerminal(Termination t) {
  return t != Termination::None && t != Termination::StepLimit && t != Termination::NoProgress;
}

std::uint8_t validMoveMask(const Environment& env) {
  std::uint8_t mask = 0;
  for (grid::Move m : grid::kAllMoves) {
    if (env.isValidMove(m)) mask |= static_cast<std::uint8_t>(1u << grid::moveIndex(m));
  }
  return mask;
}

void observe(const ObservationBuilder& builder, const Environment& env, Observation& obs,
             Frame& frame) {
  builder.build(env, obs);
  quantise(obs, validMoveMask(env), frame);
}

void FrameHistory::reset(const Frame& first) {
  window_.assign(frames_, first);
}

void FrameHistory::push(const Frame& frame) {
  window_.push_back(frame);
  while (static_cast<int>(window_.size()) > frames_) window_.pop_front();
}

void FrameHistory::toState(StateBatch& out) const {
  out.clear(frames_);
  appendTo(out);
}

void FrameHistory::appendTo(StateBatch& out) const {
  std::vector<const Frame*> frames;
  for (const Frame& f : window_) frames.push_back(&f);
  appendState(frames, out);
}

int reachableTaskCells(const Environment& env) {
  int total = 0;
  for (int k = 1; k <= env.map().levels(); ++k) total += env.reachableTaskCells(k);
  return total;
}

int coveredCells(const Environment& env) {
  int remaining = 0;
  for (int k = 1; k <= env.map().levels(); ++k) remaining += env.remaining(k);
  return reachableTaskCells(env) - remaining;
}

RolloutOutcome greedyRollout(Environment& env, const ObservationBuilder& builder,
                             const Agent& agent, double tau, const StopCondition& stop) {
  RolloutOutcome outcome;
  FrameHistory history(agent.spec().frames());
  Observation obs;
  Frame frame;
  StateBatch state;
  observe(builder, env, obs, frame);
  history.reset(frame);
  // A deterministic policy that is back in the same cell with nothing new covered is probably
  // circling; the third time settles it.
  std::unordered_map<long long, int> visits;
  const long long cells = env.map().cellCount();
  while (!env.done()) {
    if (stop.shouldStop()) {
      outcome.stopped = true;
      break;
    }
    const long long key = env.map().index(env.position()) + cells * coveredCells(env);
    if (++visits[key] > 2) {
      outcome.looped = true;
      break;
    }
    history.toState(state);
    const int action = agent.greedyAction(state, frame.valid_mask, tau);
    env.step(static_cast<grid::Move>(action));
    ++outcome.decisions;
    observe(builder, env, obs, frame);
    history.push(frame);
  }
  return outcome;
}

void flyTspTour(Environment& env, PathFinder& paths, StationHops* hops,
                const std::vector<grid::Cell>& targets, const StopCondition& stop,
                std::vector<grid::Move>* issued, bool exact_allowed) {
  const TspSettings& tsp = env.settings().tsp;
  std::vector<grid::Cell> cells{env.position()};
  cells.insert(cells.end(), targets.begin(), targets.end());
  const bool exact = exact_allowed && static_cast<int>(cells.size()) <= tsp.exact_distance_limit;
  const CellDistances distances(env.map(), cells, exact);
  std::vector<int> order = nearestNeighbourPath(distances, 0, [&] { return stop.shouldStop(); });
  improveOpenPath(order, distances, tsp.neighbours, tsp.improvement_rounds,
                  [&] { return stop.shouldStop(); });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (!flyToTarget(
            env, paths, hops, cells[order[i]], [&] { return stop.shouldStop(); }, issued)) {
      break;
    }
  }
}

void repairWithTsp(Environment& env, const StopCondition& stop, std::vector<grid::Move>* issued) {
  const grid::TaskMap& map = env.map();
  PathFinder paths(map);
  StationHops hops(env);
  while (!env.done() && env.currentLevel() > 0 && !stop.shouldStop()) {
    const int level = env.currentLevel();
    std::vector<grid::Cell> cells;
    for (int i = 0; i < map.cellCount(); ++i) {
      const grid::Cell c = map.cellOf(i);
      if (map.level(c) == level && env.isReachable(c) && !env.isCovered(c)) cells.push_back(c);
    }
    flyTspTour(env, paths, &hops, cells, stop, issued);
    if (env.currentLevel() == level) break;  // no progress possible
  }
}

}  // namespace hcpp::planner::rl
