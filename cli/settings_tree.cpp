#include "cli/settings_tree.h"

#include <CLI/CLI.hpp>

#include <sstream>
#include <utility>

#include "grid/errors.h"
#include "planner/settings.h"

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
  // Flight times set the powers (battery over time): a power given beside them would be recorded
  // in the route as if it had been flown with.
  const auto number = [&registry](const std::string& key) {
    return registry.value(key).get<double>();
  };
  if (number("uav.hover_min_full") > 0 && number("uav.hover_min_empty") > 0) {
    const planner::UavSettings defaults;
    for (const auto& [key, default_w] : {std::pair{"uav.power_full_w", defaults.power_full_w},
                                         std::pair{"uav.power_empty_w", defaults.power_empty_w}}) {
      if (registry.assigned(key) && number(key) != default_w) {
        std::ostringstream message;
        message << key << " " << number(key)
                << " W is given with uav.hover_min_full and uav.hover_min_empty, which set the "
                   "powers from the battery instead; give the flight times or the powers, not both";
        throw InputError(message.str());
      }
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
