#pragma once
// The learned planners behind the Planner interface: a greedy rollout of a trained model in the
// environment (auto recharge), stopped when it loops or stalls, optionally finished by tsp.
// No torch here.
#include "planner/planner.h"

namespace hcpp::planner::rl {

// Adds dqn, ddqn, dueling, d3qn and moe-d3qn to the planner registry (idempotent), as learned
// planners: makePlanner(name, options) plans with options.model_path (a model from hcpp train)
// and throws InputError when there is none. plan() throws InputError when the model does not
// exist, is not a model, was trained for another algorithm, or does not fit the map's
// observation shape.
void registerLearnedPlanners();

}  // namespace hcpp::planner::rl
