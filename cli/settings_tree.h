#pragma once
// The program-wide settings tree: every module's settings structs (planner, observation,
// network/training, export, taskmap) bound to one registry, filled from the defaults,
// --preset, --config FILE and --set KEY=VALUE in that order. A module's new section is bound in
// registerAllSettings.
#include <string>
#include <vector>

#include "cli/taskmap_settings.h"
#include "geo/export.h"
#include "grid/settings_registry.h"
#include "planner/observation.h"
#include "planner/rl/rl_settings.h"
#include "planner/settings.h"

namespace CLI {
class App;
}

namespace hcpp::cli {

struct AllSettings {
  planner::PlannerSettings planner;
  planner::ObservationSettings observation;
  planner::rl::RlSettings rl;           // network.*, training.*
  geo::ExportSettings export_settings;  // export.*
  TaskMapSettings taskmap;              // taskmap.*: the task-map options of taskmap and run
};

struct SettingsOptions {
  std::string preset;  // "" or "paper" (energy.units=cells), applied before the config file
  std::string config_file;
  std::vector<std::string> overrides;
  // A command's own defaults for this run (KEY=VALUE), applied after the preset and before the
  // config file, so either of those still overrides them; `defaults_source` names the option
  // that brought them in for an error message (e.g. the fine-tune settings of --init).
  std::vector<std::string> command_defaults;
  std::string defaults_source;
};

// Adds --preset, --config and --set to a subcommand.
void addSettingsOptions(CLI::App& command, SettingsOptions& options);

// Binds every section of `settings` to `registry`.
void registerAllSettings(grid::SettingsRegistry& registry, AllSettings& settings);

// Defaults, then the preset, then the command's defaults, then the config file, then each --set;
// throws InputError naming the file or option.
void loadSettings(const SettingsOptions& options, grid::SettingsRegistry& registry);

// With the paper's per-cell units (energy.units=cells, --preset paper) the UAV's battery, tank,
// powers, rate and swath play no part (only its two speeds time the flight): a note naming the
// --set uav.* options given that do nothing, or "" when there are none.
std::string ignoredInPaperUnitsNote(const SettingsOptions& options,
                                    const planner::PlannerSettings& settings);

// `--steps N` of compare and sensitivity is training.steps=N in the tree (after loadSettings;
// 0 = not given), so what a run records is what it trained with. train and run pass theirs as
// TrainRequest::steps instead, because it must also override the budget of a resumed
// checkpoint, whose own settings otherwise win over the tree.
void applyStepsOption(long steps, grid::SettingsRegistry& registry);

}  // namespace hcpp::cli
