#pragma once
// What `train`, `run`, `compare` and `sensitivity` share about training: the request built from
// the settings tree, and progress printed a line (or a mark) per tenth of the run.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

#include "cli/settings_tree.h"
#include "planner/rl/trainer.h"

namespace hcpp::cli {

planner::rl::TrainRequest makeTrainRequest(const AllSettings& settings, const grid::TaskMap& map,
                                           const std::string& map_path, const std::string& algo,
                                           std::uint64_t seed, long steps,
                                           const std::string& model_path);

// Progress for logs as well as terminals: "0%..10%.." marks, or with `lines` one line per tenth
// with steps/s, ETA and the best greedy efficiency so far.
std::function<void(const planner::rl::TrainProgress&)> tenthsProgress(std::ostream& err,
                                                                      bool lines);

}  // namespace hcpp::cli
