#pragma once
// Model files: the agent's weights plus everything needed to rebuild the network and the
// observation (algorithm, network settings, observation settings and shape, the map it was
// trained on), so planning needs no other flag. No torch here.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/rl/agent.h"

namespace hcpp::planner::rl {

inline constexpr int kModelFormatVersion = 1;

// The meta JSON of a model or checkpoint for this spec.
nlohmann::json modelMeta(const AgentSpec& spec, const ObservationSettings& observation);

struct LoadedModel {
  AgentSpec spec;
  ObservationSettings observation;
  nlohmann::json meta;
  double plan_tau = 1.0;  // gate temperature the greedy policy uses (tau at the end of training)
  std::unique_ptr<Agent> agent;
};

// Reads a model file; throws InputError naming the file when it is not an hcpp model.
LoadedModel loadModel(const std::string& path, const std::string& device = "cpu");

// The model shipped in the repository's models/ folder for this algorithm (today only
// moe-d3qn: models/moe-d3qn-general.pt, a general model that plans maps it never saw), or ""
// when there is none. $HCPP_MODELS_DIR, when set, is searched instead of the built-in folder.
std::string shippedModelPath(Algorithm algorithm);

// The largest map side a general model (trained on generated maps, observation.mode general)
// was trained on, from its "trained_for"; 0 for a model trained on one map. Larger maps are
// planned hierarchically (hierarchical.h).
int generalModelMaxSide(const nlohmann::json& meta);

// Rebuilds spec and observation settings from meta (throws InputError naming `source`).
void specFromMeta(const nlohmann::json& meta, const std::string& source, AgentSpec& spec,
                  ObservationSettings& observation);

}  // namespace hcpp::planner::rl
