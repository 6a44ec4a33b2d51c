#include "cli/settings_tree.h"

#include <CLI/CLI.hpp>

#include "grid/errors.h"

namespace hcpp::cli {

void addSettingsOptions(CLI::App& command, SettingsOptions& options) {
  command
      .add_option("--preset", options.preset,
                  "paper: the paper's per-cell energy model (energy.units=cells), to reproduce "
                  "its experiments; default: the physical UAV of uav.*")
      ->check(CLI::IsMember({"paper"}));
  command.add_option("--config", options.config_file,
                     "JSON settings file (see `hcpp config dump`)");
  command.add_option("--set", options.overrides,
                     "Override one setting, KEY=VALUE (e.g. reward.cover=12); repeatable");
}

void registerAllSettings(grid::SettingsRegistry& registry, AllSettings& settings) {
  planner::registerPlannerSettings(registry, settings.planner);
  planner::registerObservationSettings(registry, settings.observation);
  geo::registerExportSettings(registry, settings.export_settings);
  planner::rl::registerRlSettings(registry, settings.rl);
  registerTaskMapSettings(registry, settings.taskmap);
}

void loadSettings(const SettingsOptions& options, grid::SettingsRegistry& registry) {
  if (options.preset == "paper") registry.applyOverride("energy.units=cells", "--preset paper");
  for (const std::string& assignment : options.command_defaults) {
    registry.applyOverride(assignment, options.defaults_source);
  }
  if (!options.config_file.empty()) registry.applyFile(options.config_file);
  // A bad --set is a command-line mistake (exit 1); a bad config file is a bad input (exit 2).
  for (const std::string& assignment : options.overrides) {
    try {
      registry.applyOverride(assignment, "--set");
    } catch (const InputError& e) {
      throw CLI::ValidationError(e.what());
    }
  }
}

void applyStepsOption(long steps, grid::SettingsRegistry& registry) {
  if (steps > 0) registry.applyOverride("training.steps=" + std::to_string(steps), "--steps");
}

}  // namespace hcpp::cli
