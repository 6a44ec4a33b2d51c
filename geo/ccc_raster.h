#pragma once
// `--index ccc`: the SL2P canopy chlorophyll content of every pixel of Sentinel-2 L2A bands, at
// the bands' native (20 m) resolution, before anything is warped onto the task-map grid. The
// result is an in-memory Float32 raster in ug/cm^2 (NaN where the pixel is invalid) that the
// task-map builder then treats like a CCC product. docs/geo.md, "--index ccc", describes it.
#include <gdal_priv.h>
#include <ogr_geometry.h>

#include <map>
#include <string>
#include <vector>

#include "geo/sl2p.h"
#include "geo/taskmap_builder.h"
#include "grid/gdal_support.h"

namespace hcpp::geo {

struct CccRaster {
  std::vector<float> values;  // row-major, the MEM dataset's buffer
  grid::DatasetPtr ds;        // one Float32 band over `values`, in the bands' CRS and grid
  // Pixel statuses (inside the AOI when one was given), and pixels masked by the SCL band.
  Sl2pCounts counts;
  long long cloud_masked = 0;         // counted within counts[NoData]
  double min = 0, max = 0, mean = 0;  // of the valid pixels (inside the AOI)
  // Provenance for the task map: bands, scaling, angles, satellite, coefficients, counts.
  std::map<std::string, std::string> metadata;
  // The option name and band of every input read, for the task map's source_* keys.
  std::vector<std::pair<std::string, BandSource>> sources;
};

// The bands of `options` after filling the missing ones from INPUT (a SAFE folder or its
// MTD_MSIL2A.xml: the R20m files; a multi-band raster: bands whose description names them).
// Throws InputError naming the first missing band.
std::vector<std::pair<std::string, BandSource>> cccBandSources(const TaskMapOptions& options);

// A multi-band raster's bands by the Sentinel-2 band their description names ("B05", "B8A"; a
// description "b5" or "B05" both give "B05"); empty when the file is no raster or names none.
std::map<std::string, int> describedBands(const std::string& path);

// Computes CCC over the bands' whole grid. `aoi_wgs84` (may be null) restricts the counts and
// statistics to the field. `progress` reports 0..1. Throws InputError naming the option.
CccRaster computeCccRaster(const TaskMapOptions& options, const OGRGeometry* aoi_wgs84,
                           const std::function<bool(double)>& progress);

}  // namespace hcpp::geo
