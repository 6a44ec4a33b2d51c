#include "experiment/run_record.h"

namespace hcpp::experiment {

nlohmann::json runRecordToJson(const RunRecord& record) {
  return {{"route", grid::routeToJson(record.route)},
          {"train_seconds", record.train_seconds},
          {"curve_steps", record.curve_steps},
          {"curve_rewards", record.curve_rewards}};
}

RunRecord runRecordFromJson(const nlohmann::json& json, const std::string& source) {
  RunRecord record;
  record.route = grid::routeFromJson(json.at("route"), source);
  record.train_seconds = json.value("train_seconds", 0.0);
  record.curve_steps = json.value("curve_steps", std::vector<double>{});
  record.curve_rewards = json.value("curve_rewards", std::vector<double>{});
  return record;
}

}  // namespace hcpp::experiment
