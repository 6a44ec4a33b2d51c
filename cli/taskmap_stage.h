#pragma once
// The task-map stage shared by `hcpp taskmap` and `hcpp run`: its command-line options and the
// work (check the outputs, build the map, write the GeoTIFF, its QGIS style and a preview).
#include <string>
#include <vector>

#include "cli/app.h"
#include "grid/task_map.h"

namespace CLI {
class App;
}

namespace hcpp::cli {

struct TaskmapCliOptions {
  std::string input;
  int band = 1;
  std::string index = "none";
  std::string b4, b5, b6, b8, b8a;
  std::string nodata;
  std::string scale, offset;  // physical = stored x scale + offset, overriding the file's tags
  double cell_size = 0.0;
  bool cell_size_given = false;  // without --cell-size: the UAV's swath width (uav.swath_m)
  std::string crs = "auto";
  std::string resampling = "average";
  std::string aoi;
  int levels = 3;
  std::string thresholds;
  bool quantiles = false;
  std::string floor;
  bool invert = false;
  double min_valid = 0.5;
  int min_patch_cells = 0;
  std::vector<std::string> obstacles;
  double obstacle_buffer = 0.0;
  std::vector<std::string> station_files;
  std::vector<std::string> stations;
  std::string start;
};

struct TaskmapOutputs {
  std::string tif;        // the task-map GeoTIFF
  std::string preview;    // "" = no preview picture
  bool qml = true;        // write the QGIS style beside the GeoTIFF
  bool progress = false;  // progress on stderr even when it is not a terminal
};

// Every option of the task-map stage but INPUT and the outputs.
void addTaskmapOptions(CLI::App& cmd, TaskmapCliOptions& o);

// Every input file the options name (for "is this output also an input" and staleness checks).
std::vector<std::string> taskmapInputFiles(const TaskmapCliOptions& o);

// Builds and writes the task map, prints a one-line summary; throws InputError.
grid::TaskMap runTaskmapStage(const TaskmapCliOptions& o, const TaskmapOutputs& out,
                              Terminal& terminal);

}  // namespace hcpp::cli
