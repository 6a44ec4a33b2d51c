#pragma once
// The task-map stage shared by `hcpp taskmap` and `hcpp run`: its command-line options and the
// work (check the outputs, build the map, write the GeoTIFF, its QGIS style and a preview).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/app.h"
#include "cli/taskmap_settings.h"
#include "geo/taskmap_builder.h"
#include "grid/task_map.h"

namespace CLI {
class App;
}

namespace hcpp::cli {

struct TaskMapCliOptions {
  // The taskmap.* settings. addTaskMapOptions binds the flags to it; after
  // resolveTaskMapSettings it holds what the map is built with.
  TaskMapSettings settings;
  bool cell_size_given = false;  // --cell-size given (then 0 is refused, not uav.swath_m)
  // For each flag addTaskMapOptions adds for a setting: copies it into the tree when given (they
  // ask the CLI::App whether it was, so they live as long as the command does).
  std::vector<std::function<void(const TaskMapSettings& flags, TaskMapSettings& tree)>>
      flags_over_tree;

  // Command line only (see cli/taskmap_settings.h).
  std::string input;
  std::string b4, b5, b6, b8, b8a;
  // --index ccc: its other bands and the scene classification.
  std::string b3, b7, b11, b12, scl;
  std::string aoi;
  std::vector<std::string> obstacles;
  std::vector<std::string> station_files;
  std::vector<std::string> stations;
  std::string start;
};

struct TaskMapOutputs {
  std::string tif;        // the task-map GeoTIFF
  std::string preview;    // "" = no preview picture
  bool qml = true;        // write the QGIS style beside the GeoTIFF
  bool progress = false;  // progress on stderr even when it is not a terminal
};

// Every option of the task-map stage but INPUT and the outputs.
void addTaskMapOptions(CLI::App& cmd, TaskMapCliOptions& o);

// The settings the map is built with: `tree` (defaults, --preset, --config, --set) with every
// flag the command line gave on top (flags win, as --steps does over training.steps), and a cell
// size of 0 made `swath_m` (uav.swath_m). Writes them into `tree` too, so the registry records
// what is built; o.settings is then the same.
void resolveTaskMapSettings(TaskMapCliOptions& o, TaskMapSettings& tree, double swath_m);

// The builder's options: the one conversion from the command line's form; throws InputError
// naming the option.
geo::TaskMapOptions taskMapOptions(const TaskMapCliOptions& o);

// What `hcpp run` compares to decide whether the task map is up to date: the registry's
// taskmap.* tree (`settings`, after resolveTaskMapSettings) and every command-line-only option.
nlohmann::json taskMapSignature(const TaskMapCliOptions& o, const nlohmann::json& settings);

// The SL2P coefficient folder: --sl2p, else the taskmap.sl2p_dir setting, else $HCPP_SL2P_DIR.
std::string sl2pFolder(const TaskMapCliOptions& o);

// Every input file the options name (for "is this output also an input").
std::vector<std::string> taskMapInputFiles(const TaskMapCliOptions& o);

// Every file the build reads (geo::taskMapSourceFiles: sidecars, folder contents, the SL2P
// folder's files): what `hcpp run` fingerprints to decide whether the task map is up to date.
std::vector<std::string> taskMapSourceFiles(const TaskMapCliOptions& o);

// Builds and writes the task map, prints a one-line summary; throws InputError.
grid::TaskMap runTaskMapStage(const TaskMapCliOptions& o, const TaskMapOutputs& out,
                              Terminal& terminal);

}  // namespace hcpp::cli
