#pragma once
// Raster (a CCC product or Sentinel-2 reflectance bands) -> georeferenced task map, the paper's
// section 2.1. docs/geo.md describes every step and default.
//
//   1. open the input(s); values that are nodata, NaN or +-inf are invalid;
//   2. choose the metric grid: CRS (a UTM zone by default), extent of the AOI or of the valid data
//      snapped to the cell size;
//   3. GDAL's warper resamples each band onto that grid (average of the valid pixels) together
//      with a validity mask, whose average is each cell's valid-pixel share;
//   4. cells are classified into K priority levels by thresholds (the paper's CCC thresholds, or
//      given, or equal-count quantiles); small patches are merged (OpenCV connected components);
//   5. obstacles are burnt in with GDAL's rasterizer (all touched), stations and start placed.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "geo/lon_lat.h"
#include "geo/sl2p.h"
#include "grid/task_map.h"

namespace hcpp::geo {

// A chlorophyll proxy computed from Sentinel-2 reflectance instead of a CCC product.
enum class ChlorophyllIndex {
  None,       // the input band holds CCC (or any value to classify) directly
  CIRedEdge,  // B8A/B5 - 1
  NDRE,       // (B8A-B5)/(B8A+B5)
  NDVI,       // (B8-B4)/(B8+B4)
  MTCI,       // (B6-B5)/(B5-B4)
  CCC,        // canopy chlorophyll content, ug/cm^2, by the SL2P network (geo/sl2p.h)
};

enum class Resampling { Average, Bilinear, Nearest };

// "FILE" or "FILE:BAND" (band 1 by default).
struct BandSource {
  std::string path;
  int band = 1;
  bool empty() const { return path.empty(); }
};

// The paper's CCC thresholds: below 100000 non-task, then priority III, II and I from 230000 and
// 410000; the last value is the upper cap (none).
std::vector<double> paperThresholds();

struct TaskMapOptions {
  std::string input;  // the CCC raster; may be empty when every index band is given
  int band = 1;

  ChlorophyllIndex index = ChlorophyllIndex::None;
  BandSource b4, b5, b6, b8, b8a;  // Sentinel-2 bands for --index (a file or FILE:BAND)

  // --index ccc (geo/ccc_raster.h): B3, B4, B5, B6, B7, B8A, B11, B12 (missing ones come from
  // INPUT: a SAFE folder's R20m files, or a stack whose band descriptions name them), the L2A
  // scene classification to mask clouds and shadows, the SL2P coefficient folder, and what the
  // product's metadata (MTD_MSIL2A.xml, MTD_TL.xml) would otherwise give.
  BandSource b3, b7, b11, b12;
  BandSource scl;
  std::string sl2p_dir;
  std::optional<Satellite> satellite;
  std::optional<double> sun_zenith, sun_azimuth, view_zenith, view_azimuth;  // degrees
  // Pixels outside the network's definition domain: invalid (false), or kept with their value
  // and only counted, as the S2 Toolbox's output band keeps them (true, --ccc-domain keep).
  bool ccc_keep_out_of_domain = false;

  std::optional<double> nodata;  // overrides the file's nodata (in stored units)
  // Physical value = stored x scale + offset for every input band, overriding its scale/offset
  // tags (and, for --index bands, the x10000 reflectance guess). Thresholds and floors are in the
  // physical units.
  std::optional<double> scale;
  std::optional<double> offset;
  double cell_size = 20.0;       // metres
  std::string crs = "auto";      // "auto" or anything GDAL's SetFromUserInput reads
  Resampling resampling = Resampling::Average;
  std::string aoi;  // OGR vector of polygons: the field boundary

  int levels = 3;
  // K+1 strictly increasing values: the non-task floor, the K-1 level boundaries, the upper cap
  // (inf for none). Empty: the paper's thresholds for a CCC input (levels must then be 3).
  std::vector<double> thresholds;
  bool quantiles = false;       // level boundaries from equal-count quantiles above the floor
  std::optional<double> floor;  // the non-task floor for quantiles
  bool invert = false;          // lowest values are level 1
  double min_valid = 0.5;       // a cell needs this share of valid pixels
  int min_patch_cells = 0;      // priority patches smaller than this merge into a neighbour

  std::vector<std::string> obstacles;      // OGR vectors of any geometry type
  // Metres added around every obstacle. Cells are burnt where they touch the grown shape, so a
  // route, corners included, keeps at least this far from the obstacle itself: by default half
  // a T40's 3.15 m span plus 1.5 m for positioning error (a pole in a cell corner was flown past
  // at 2 m with no margin).
  double obstacle_buffer = 3.0;
  std::vector<std::string> station_files;  // OGR point layers
  std::vector<LonLat> stations;            // WGS84
  std::optional<LonLat> start;             // default: the first station
};

// Progress in [0, 1] with a short stage name, GDAL style; return false to cancel (InputError).
using ProgressFn = std::function<bool(double fraction, const std::string& stage)>;

// Builds the task map; metadata() records where it came from and every choice made (docs/geo.md).
// Throws InputError, one line naming the file or option and what to do.
grid::TaskMap buildTaskMap(const TaskMapOptions& options, const ProgressFn& progress = {});

// Every file buildTaskMap reads for `options`, for a caller that must notice when any changes:
// each input as GDAL opens it (a shapefile's .shx, .dbf and .prj, a raster's .aux.xml or world
// file), every file below an input folder (a SAFE product, a patch's band files) and below the
// SL2P coefficient folder. A path GDAL cannot open stands for itself.
std::vector<std::string> taskMapSourceFiles(const TaskMapOptions& options);

// The WKT of a task-map CRS definition ("EPSG:32633", a WKT string; not "auto"); throws
// InputError naming `what` when it is not understood, or not projected in metres.
std::string taskMapCrsWkt(const std::string& definition, const std::string& what);

// Parsers for the command line; throw InputError naming `option`.
BandSource parseBandSource(const std::string& text, const std::string& option);
LonLat parseLonLat(const std::string& text, const std::string& option);
std::vector<double> parseThresholds(const std::string& text, const std::string& option);
// parseThresholds, then the checks buildTaskMap makes of them for `levels` levels (K+1 strictly
// increasing values), so that `hcpp config check` refuses what a build would.
std::vector<double> parseThresholdsForLevels(const std::string& text, int levels,
                                             const std::string& option);
ChlorophyllIndex parseIndex(const std::string& name);
Resampling parseResampling(const std::string& name);
const char* indexName(ChlorophyllIndex index);
const char* resamplingName(Resampling resampling);  // what parseResampling reads

// The EPSG code of the WGS84 UTM zone containing (lon, lat): 326zz north, 327zz south.
int utmEpsgFor(double lon, double lat);

}  // namespace hcpp::geo
