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

struct TaskMapCliOptions {
  std::string input;
  int band = 1;
  std::string index = "none";
  std::string b4, b5, b6, b8, b8a;
  // --index ccc: its other bands, the scene classification, the SL2P coefficients (else the
  // taskmap.sl2p_dir setting, else $HCPP_SL2P_DIR) and what the product metadata would say.
  std::string b3, b7, b11, b12, scl;
  std::string sl2p;
  std::string sl2p_setting;  // taskmap.sl2p_dir from --config/--set
  std::string satellite;
  std::string sun_zenith, sun_azimuth, view_zenith, view_azimuth;
  std::string ccc_domain = "invalid";  // or "keep"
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

struct TaskMapOutputs {
  std::string tif;        // the task-map GeoTIFF
  std::string preview;    // "" = no preview picture
  bool qml = true;        // write the QGIS style beside the GeoTIFF
  bool progress = false;  // progress on stderr even when it is not a terminal
};

// Every option of the task-map stage but INPUT and the outputs.
void addTaskMapOptions(CLI::App& cmd, TaskMapCliOptions& o);

// The SL2P coefficient folder: --sl2p, else the taskmap.sl2p_dir setting, else $HCPP_SL2P_DIR.
std::string sl2pFolder(const TaskMapCliOptions& o);

// Every input file the options name (for "is this output also an input" and staleness checks).
std::vector<std::string> taskMapInputFiles(const TaskMapCliOptions& o);

// Builds and writes the task map, prints a one-line summary; throws InputError.
grid::TaskMap runTaskMapStage(const TaskMapCliOptions& o, const TaskMapOutputs& out,
                              Terminal& terminal);

}  // namespace hcpp::cli
