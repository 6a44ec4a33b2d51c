#include "cli/taskmap_settings.h"

#include "grid/task_map.h"

namespace hcpp::cli {

void registerTaskMapSettings(grid::SettingsRegistry& r, TaskMapSettings& s) {
  // The ranges are the builder's checks, so a bad config value is refused naming its key.
  constexpr double kBig = 1e9;
  r.addInt("taskmap.band", &s.band, 1, 1000000, "band of INPUT holding CCC (--band)");
  r.addChoice("taskmap.index", &s.index, {"none", "cire", "ndre", "ndvi", "mtci", "ccc"},
              "derive the value from Sentinel-2 bands instead of reading CCC (--index)");
  r.addDouble("taskmap.cell_size", &s.cell_size, 0, kBig,
              "cell side, m; 0 = the UAV's swath width uav.swath_m (--cell-size)");
  r.addString("taskmap.crs", &s.crs, "task-map CRS: auto (UTM zone of the area) or EPSG:N (--crs)");
  r.addChoice("taskmap.resampling", &s.resampling, {"average", "bilinear", "nearest"},
              "how pixels become cells (--resampling)");
  r.addInt("taskmap.levels", &s.levels, 1, grid::kMaxLevels,
           "number of priority levels K (--levels)");
  r.addString("taskmap.thresholds", &s.thresholds,
              "K+1 increasing values t0..tK, comma-separated; \"\" = the paper's CCC thresholds "
              "(--thresholds)");
  r.addBool("taskmap.quantiles", &s.quantiles,
            "levels from equal-count quantiles of the cells above the floor (--quantiles)");
  r.addNumberText("taskmap.floor", &s.floor, "non-task floor for quantiles; \"\" = none (--floor)");
  r.addBool("taskmap.invert", &s.invert, "lowest values are level 1 (--invert)");
  r.addDouble("taskmap.min_valid", &s.min_valid, 0, 1,
              "share of valid pixels a cell needs (--min-valid)");
  r.addInt("taskmap.min_patch_cells", &s.min_patch_cells, 0, 1000000000,
           "merge priority patches smaller than this, 8-connected; 0 = off (--min-patch-cells)");
  r.addDouble("taskmap.obstacle_buffer", &s.obstacle_buffer, 0, kBig,
              "safety margin around obstacles, m (--obstacle-buffer)");
  r.addChoice("taskmap.ccc_domain", &s.ccc_domain, {"invalid", "keep"},
              "pixels outside the SL2P definition domain: invalid, or keep their value "
              "(--ccc-domain)");
  r.addNumberText("taskmap.nodata", &s.nodata,
                  "nodata value overriding the file's; \"\" = the file's (--nodata)");
  r.addNumberText("taskmap.scale", &s.scale,
                  "physical = stored x scale + offset, overriding the band's tags; \"\" = the tags "
                  "(--scale)");
  r.addNumberText("taskmap.offset", &s.offset,
                  "offset added after scale; \"\" = the tag (--offset)");
  r.addString("taskmap.sl2p_dir", &s.sl2p_dir,
              "SL2P coefficient folder for --index ccc (S2A/ and S2B/LAI_Cab, e.g. SNAP's "
              "auxdata 3_0); \"\" falls back to $HCPP_SL2P_DIR (--sl2p)");
  r.addString("taskmap.satellite", &s.satellite,
              "S2A or S2B for --index ccc; \"\" = the product's metadata or name (--satellite)");
  r.addNumberText("taskmap.sun_zenith", &s.sun_zenith,
                  "mean sun zenith angle, degrees; \"\" = MTD_TL.xml (--sun-zenith)");
  r.addNumberText("taskmap.sun_azimuth", &s.sun_azimuth,
                  "mean sun azimuth angle, degrees; \"\" = MTD_TL.xml (--sun-azimuth)");
  r.addNumberText("taskmap.view_zenith", &s.view_zenith,
                  "mean view zenith angle, degrees; \"\" = MTD_TL.xml (--view-zenith)");
  r.addNumberText("taskmap.view_azimuth", &s.view_azimuth,
                  "mean view azimuth angle, degrees; \"\" = MTD_TL.xml (--view-azimuth)");
}

}  // namespace hcpp::cli
