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

std::string ignoredInPaperUnitsNote(const SettingsOptions& options,
                                    const planner::PlannerSettings& settings) {
  if (settings.energy.units != "cells") return "";
  std::string ignored;
  for (const std::string& assignment : options.overrides) {
    const std::string key = assignment.substr(0, assignment.find('='));
    if (key.rfind("uav.", 0) != 0 || key == "uav.spray_speed_m_s" ||
        key == "uav.transit_speed_m_s") {
      continue;
    }
    ignored += (ignored.empty() ? "" : ", ") + key;
  }
  if (ignored.empty()) return "";
  return ignored +
         " do nothing in the paper's per-cell units (energy.units=cells, --preset "
         "paper), whose battery and tank are energy.*; leave out --preset paper for "
         "the physical UAV";
}

void applyStepsOption(long steps, grid::SettingsRegistry& registry) {
  if (steps > 0) registry.applyOverride("training.steps=" + std::to_string(steps), "--steps");
}

}  // namespace hcpp::cli
