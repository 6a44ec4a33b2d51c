#pragma once
// DQfD's demonstrations (Hester et al. 2018; training.demo_share): a planner's route on each
// demonstration map, flown once in a fresh environment into a replay of its own. No torch here.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/replay_buffer.h"

namespace hcpp::planner::rl {

// One map demonstrated on, and the seed its episode resets with.
struct DemoSource {
  const grid::TaskMap* map = nullptr;
  std::uint64_t seed = 0;
  PlannerSettings settings;
};

// Flies `route`, a planner's whole route from env's state, step by step: each step's move is
// issued except where the environment flies the step itself (its automatic station trips), and
// the flight stops where it leaves the route. `on_step` gets every issued move and its result.
// Returns how many of the route's steps were flown as the route flies them.
std::size_t replayRoute(Environment& env, const std::vector<grid::RouteStep>& route,
                        const std::function<void(grid::Move, const StepResult&)>& on_step);

// The demonstrations of `sources` by spec.training.demo_planner, with the trainer's n-step
// returns and reward scale. tsp's tour is replayed as the moves it issued. A planner that plans
// a whole route (swath) may fly home before the battery asks for it: the replay issues those
// moves itself, leaves the environment's automatic station trips to the environment, and ends a
// map's demonstration where the flight leaves the route. `replayed`, when given, receives per
// source how many of the route's steps the replay flew (every one, unless it left the route).
// Throws PlanningError when no source gave a move.
std::unique_ptr<ReplayBuffer> demonstrations(const std::vector<DemoSource>& sources,
                                             const AgentSpec& spec,
                                             const ObservationSettings& observation,
                                             const StopCondition& stop,
                                             std::vector<std::size_t>* replayed = nullptr);

}  // namespace hcpp::planner::rl
