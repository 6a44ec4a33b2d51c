#include "cli/training_support.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <ostream>

#include "grid/errors.h"
#include "planner/rl/model_file.h"

namespace hcpp::cli {

planner::rl::TrainRequest makeTrainRequest(const AllSettings& settings, const grid::TaskMap* map,
                                           const std::string& map_path, const std::string& algo,
                                           std::uint64_t seed, long steps,
                                           const std::string& model_path) {
  planner::rl::TrainRequest request;
  request.map = map;
  request.map_path = map_path;
  request.planner = settings.planner;
  request.observation = settings.observation;
  request.rl = settings.rl;
  request.algorithm = planner::rl::parseAlgorithm(algo);
  request.seed = seed;
  request.steps = steps;
  request.model_path = model_path;
  return request;
}

const std::vector<std::string>& fineTuneDefaults() {
  static const std::vector<std::string> kDefaults = {
      "training.steps=10000", "training.eps_max=0.2", "training.demo_share=0.25",
      "training.demo_pretrain=500", "training.learning_rate=3e-4"};
  return kDefaults;
}

SettingsOptions withFineTuneDefaults(SettingsOptions settings, const std::string& init) {
  if (!init.empty()) {
    settings.command_defaults = fineTuneDefaults();
    settings.defaults_source = "--init";
  }
  return settings;
}

std::string fineTuneDefaultsText() {
  std::string text;
  for (const std::string& assignment : fineTuneDefaults()) {
    text += (text.empty() ? "" : ", ") + assignment;
  }
  return text;
}

namespace {
constexpr int kPaperScaleSide = 24;
constexpr int kFineTuneEvalEvery = 500;
}  // namespace

int fineTuneEvalEvery(const grid::TaskMap& map) {
  return std::max(map.rows(), map.cols()) <= kPaperScaleSide ? kFineTuneEvalEvery : 2000;
}

std::string fineTuneEvalText() {
  return "on maps up to " + std::to_string(kPaperScaleSide) + " cells a side an evaluation every " +
         std::to_string(kFineTuneEvalEvery) + " steps";
}

std::string initModelPath(const std::string& init, const std::string& algo) {
  if (init.empty()) return init;
  if (init != "general") {
    // Before the work, not after a task-map stage: a mistyped file must cost nothing.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(init, ec)) {
      throw InputError("--init " + init + ": file not found (a model file, or 'general')");
    }
    return init;
  }
  const std::string shipped = planner::rl::shippedModelPath(planner::rl::parseAlgorithm(algo));
  if (shipped.empty()) {
    throw CLI::ValidationError(
        "--init", "no general model is shipped for " + algo + " (there is one for moe-d3qn)");
  }
  return shipped;
}

std::function<void(const planner::rl::TrainProgress&)> tenthsProgress(std::ostream& err,
                                                                      bool lines) {
  auto shown = std::make_shared<long>(-1);
  return [&err, lines, shown](const planner::rl::TrainProgress& p) {
    const long tenth = p.total > 0 ? 10 * p.step / p.total : 0;
    if (tenth == *shown) return;
    *shown = tenth;
    if (!lines) {
      err << (tenth == 0 ? "training " : "") << tenth * 10 << "%.." << std::flush;
      return;
    }
    err << "  " << p.step << "/" << p.total << " steps, " << std::fixed << std::setprecision(0)
        << p.steps_per_second << "/s, ETA " << p.eta_seconds << " s, best greedy efficiency "
        << std::setprecision(3) << p.best_efficiency << std::defaultfloat << "\n";
  };
}

}  // namespace hcpp::cli
