#pragma once
// The task-map options a config file can hold: taskmap.* in the settings tree. They are kept as
// the command line writes them (names, and text where "" means "not given"), so that one struct
// serves the flags of `hcpp taskmap` and `hcpp run`, the registry and the stage signature of
// `hcpp run`. Their defaults are read from geo::TaskMapOptions, the builder's own, so they are
// written once; the one conversion back is taskMapOptions (cli/taskmap_stage.h).
//
// The file-valued and list options (INPUT, --aoi, --bN, --scl, --obstacles, --stations,
// --station, --start) stay on the command line: they name one field's files, which a config file
// shared between fields should not.
#include <string>

#include "geo/taskmap_builder.h"
#include "grid/settings_registry.h"

namespace hcpp::cli {

struct TaskMapSettings {
  int band = geo::TaskMapOptions{}.band;
  std::string index = geo::indexName(geo::TaskMapOptions{}.index);
  // 0: the UAV's swath width (uav.swath_m), so that one pass sprays one row of cells; the
  // builder's own default (a 20 m Sentinel-2 pixel) is for library callers.
  double cell_size = 0.0;
  std::string crs = geo::TaskMapOptions{}.crs;
  std::string resampling = geo::resamplingName(geo::TaskMapOptions{}.resampling);
  int levels = geo::TaskMapOptions{}.levels;
  std::string thresholds;  // "": the paper's (the builder's empty list)
  bool quantiles = geo::TaskMapOptions{}.quantiles;
  std::string floor;  // "": none
  bool invert = geo::TaskMapOptions{}.invert;
  double min_valid = geo::TaskMapOptions{}.min_valid;
  int min_patch_cells = geo::TaskMapOptions{}.min_patch_cells;
  double obstacle_buffer = geo::TaskMapOptions{}.obstacle_buffer;
  std::string ccc_domain = geo::TaskMapOptions{}.ccc_keep_out_of_domain ? "keep" : "invalid";
  std::string nodata;         // "": the file's
  std::string scale, offset;  // "": the band's tags
  std::string sl2p_dir;       // "": $HCPP_SL2P_DIR
  std::string satellite;      // "": the product's metadata or name
  std::string sun_zenith, sun_azimuth, view_zenith, view_azimuth;  // "": MTD_TL.xml
};

// Binds every field to taskmap.<field>, as planner::registerPlannerSettings binds the planner's.
void registerTaskMapSettings(grid::SettingsRegistry& registry, TaskMapSettings& settings);

}  // namespace hcpp::cli
