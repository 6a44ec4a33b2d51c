#pragma once
// Greedy rollouts of a trained agent (planning and the trainer's evaluations), and finishing an
// unfinished flight with the tsp tour (--repair). No torch here.
#include <deque>
#include <vector>

#include "planner/environment.h"
#include "planner/grid_paths.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/station_hops.h"

namespace hcpp::planner::rl {

// The valid moves of the current state as a bit mask (bit a = grid::Move a).
std::uint8_t validMoveMask(const Environment& env);

// The observation of env's current state and its frame (the quantised planes and valid moves),
// which rollouts, the beam and the rollout search feed to the agent.
void observe(const ObservationBuilder& builder, const Environment& env, Observation& obs,
             Frame& frame);

// The last T frames of an episode; before T frames exist the first one is repeated, as the
// replay buffer does.
class FrameHistory {
 public:
  explicit FrameHistory(int frames) : frames_(frames) {}
  void reset(const Frame& first);
  void push(const Frame& frame);
  // The state batch of one state, built from the frames.
  void toState(StateBatch& out) const;
  // Appends this state to a batch of states with the same number of frames.
  void appendTo(StateBatch& out) const;

 private:
  int frames_;
  std::deque<Frame> window_;
};

int coveredCells(const Environment& env);
int reachableTaskCells(const Environment& env);

struct RolloutOutcome {
  bool looped = false;   // the same cell with the same coverage came round a third time
  bool stopped = false;  // the stop condition fired
  int decisions = 0;
};

// Time-limit endings (T_max, N_max) are truncations: the state still has a future, so the
// n-step target bootstraps from it. Everything else really ends the episode.
bool isTerminal(Termination t);

// Flies the greedy policy (invalid moves always masked) until the episode ends, it loops, or
// `stop` fires.
RolloutOutcome greedyRollout(Environment& env, const ObservationBuilder& builder,
                             const Agent& agent, double tau, const StopCondition& stop);

// Visits `targets` in the tsp planner's order (nearest neighbour + 2-opt/Or-opt from the UAV's
// position) along A* paths. The order uses geodesic distances up to tsp.exact_distance_limit
// cells when `exact_allowed` (each costs a search of the whole map), else octile ones. `hops` as
// for flyToTarget.
void flyTspTour(Environment& env, PathFinder& paths, StationHops* hops,
                const std::vector<grid::Cell>& targets, const StopCondition& stop,
                std::vector<grid::Move>* issued = nullptr, bool exact_allowed = true);

// Covers what is left with the tsp planner's tour (per level in priority order, nearest
// neighbour + 2-opt/Or-opt over geodesic distances) from the UAV's current state.
// `issued`, when given, receives every move handed to env.step (not the station trips the
// environment flies by itself), so the flight can be replayed in a fresh environment.
void repairWithTsp(Environment& env, const StopCondition& stop,
                   std::vector<grid::Move>* issued = nullptr);

}  // namespace hcpp::planner::rl
