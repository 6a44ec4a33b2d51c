#pragma once
// One finished (map, algorithm, seed) run of a comparison, as kept in
// DIR/runs/MAP__ALGO__sSEED.json so that a comparison resumes, or is run in parts and tabulated
// later (solve/resume_book.h decides when a kept record still stands).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid/route.h"

namespace hcpp::experiment {

struct RunRecord {
  grid::Route route;  // its settings hold the training budget (training.steps) too
  double train_seconds = 0;
  std::vector<double> curve_steps;    // training step at the end of each episode
  std::vector<double> curve_rewards;  // that episode's reward
};

nlohmann::json runRecordToJson(const RunRecord& record);
// Throws InputError naming `source` for a record whose route does not read.
RunRecord runRecordFromJson(const nlohmann::json& json, const std::string& source);

}  // namespace hcpp::experiment
