#pragma once
// The learned planners behind the Planner interface: a greedy rollout of a trained model in the
// environment (auto recharge), stopped when it loops or stalls, optionally finished by tsp.
// No torch here.
#include <memory>
#include <string>

#include "planner/planner.h"
#include "planner/rl/rl_settings.h"

namespace hcpp::planner::rl {

struct LearnedPlanOptions {
  std::string model_path;  // "" = train a model on the problem's map first (default settings)
  bool repair = false;     // finish an incomplete rollout with tsp
  int beam_width = 0;      // > 0: also a Q-guided beam search of this width; the better flight wins
  std::string device = "cpu";
  RlSettings training;     // used only when there is no model
};

// Throws InputError when the model does not exist, is not a model, was trained for another
// algorithm, or does not fit the map's observation shape (checked in plan()).
// "greedy" -> 0, "beam:W" -> W (1..1024); throws InputError naming --search otherwise.
int parseSearch(const std::string& text);

std::unique_ptr<Planner> makeLearnedPlanner(const std::string& algorithm,
                                            const LearnedPlanOptions& options);

// Adds dqn, ddqn, dueling, d3qn and moe-d3qn to the planner registry (idempotent). Without a
// model they train one with default settings on the problem's map, then plan.
void registerLearnedPlanners();

}  // namespace hcpp::planner::rl
