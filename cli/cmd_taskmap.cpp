// `hcpp taskmap INPUT -o TASKMAP.tif`: a CCC raster (or Sentinel-2 bands) -> task-map GeoTIFF,
// with a QGIS style beside it and an optional preview picture. docs/geo.md explains the options.
#include <CLI/CLI.hpp>

#include <memory>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/settings_tree.h"
#include "cli/taskmap_stage.h"

namespace hcpp::cli {

CommandRunner registerTaskMapCommand(CLI::App& app) {
  auto o = std::make_shared<TaskMapCliOptions>();
  auto out = std::make_shared<TaskMapOutputs>();
  auto settings_options = std::make_shared<SettingsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "taskmap", "Classify a CCC raster (or Sentinel-2 bands) into a georeferenced task map");
  cmd->add_option("INPUT", o->input,
                  "CCC raster, any format GDAL reads (optional with --index and --bN FILE)");
  cmd->add_option("-o,--output", out->tif, "Task-map GeoTIFF to write (.tif)")->required();
  addTaskMapOptions(*cmd, *o);
  cmd->add_option("--preview", out->preview,
                  "Also write a picture of the task map (.png, or .jpg for JPEG)");
  cmd->add_flag(
      "--no-qml", [out](std::int64_t n) { out->qml = n == 0; },
      "Do not write the QGIS style (.qml) beside the GeoTIFF");
  cmd->add_flag("--progress", out->progress, "Show progress on stderr even when not a terminal");
  // For taskmap.* and uav.swath_m (the default cell size), as `hcpp run` reads them.
  addSettingsOptions(*cmd, *settings_options);
  return [o, out, settings_options](Terminal& terminal) {
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(*settings_options, registry);
    resolveTaskMapSettings(*o, settings.taskmap, settings.planner.uav.swath_m);
    InterruptGuard interrupt_guard;  // Ctrl-C: the build stops, nothing is written
    runTaskMapStage(*o, *out, terminal);
    return kExitOk;
  };
}

}  // namespace hcpp::cli
