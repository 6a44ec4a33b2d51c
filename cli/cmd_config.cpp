// `hcpp config dump`: every setting with its default and a one-line description, in the JSON
// format `--config` reads. `hcpp config check FILE` reads a config file and lists every
// problem it has, one per line.
#include <CLI/CLI.hpp>

#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/settings_tree.h"
#include "geo/export.h"
#include "geo/taskmap_builder.h"
#include "grid/errors.h"
#include "planner/energy_model.h"

namespace hcpp::cli {

namespace {

struct ConfigOptions {
  std::string check_file;
};

}  // namespace

CommandRunner registerConfigCommand(CLI::App& app) {
  auto options = std::make_shared<ConfigOptions>();
  CLI::App* cmd = app.add_subcommand("config", "Show or check settings files");
  cmd->require_subcommand(1);
  CLI::App* dump = cmd->add_subcommand(
      "dump", "Print every setting with its default, as a config file for --config");
  CLI::App* check = cmd->add_subcommand("check", "Read a config file and report what is wrong");
  check->add_option("FILE", options->check_file, "Config file (JSON)")->required();
  return [options, dump, check](Terminal& terminal) {
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    if (dump->parsed()) {
      terminal.out << registry.dump().dump(2) << "\n";
    } else if (check->parsed()) {
      std::vector<std::string> problems = registry.applyFileListingProblems(options->check_file);
      // What `plan` and `run` would refuse about the settings alone: at the file's cell size,
      // or the default one (the swath). Checked on the file's valid settings, so one run lists
      // every problem.
      const bool cell_given = settings.taskmap.cell_size > 0;
      const double cell_size =
          cell_given ? settings.taskmap.cell_size : settings.planner.uav.swath_m;
      try {
        const planner::EnergyModel model(settings.planner.energy, settings.planner.uav, cell_size);
      } catch (const InputError& e) {
        problems.push_back(options->check_file + ": " + e.what() +
                           (cell_given ? "" : " (at the default cell size, uav.swath_m)"));
      }
      const std::string swath =
          planner::swathMismatchWarning(settings.planner.energy, settings.planner.uav, cell_size);
      if (!swath.empty()) {
        problems.push_back(options->check_file + ": taskmap.cell_size: " + swath +
                           "; hcpp run refuses it, as its missions would not spray what it plans");
      }
      try {
        geo::validateExportSettings(settings.export_settings, options->check_file);
      } catch (const InputError& e) {
        problems.push_back(e.what());
      }
      if (settings.taskmap.crs != "auto") {
        try {
          geo::taskMapCrsWkt(settings.taskmap.crs, "taskmap.crs");
        } catch (const InputError& e) {
          problems.push_back(options->check_file + ": " + e.what());
        }
      }
      if (!settings.taskmap.thresholds.empty()) {
        try {
          geo::parseThresholdsForLevels(settings.taskmap.thresholds, settings.taskmap.levels,
                                        "taskmap.thresholds");
        } catch (const InputError& e) {
          problems.push_back(options->check_file + ": " + e.what());
        }
      }
      if (!problems.empty()) throw InputProblems(std::move(problems));
      terminal.out << options->check_file << ": ok, " << registry.keys().size()
                   << " settings known\n";
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli
