#pragma once
// The parts buildTaskMap (geo/taskmap_builder.cpp) is made of, one file each: rasters and their
// resampling (taskmap_raster.cpp), vector files (taskmap_vector.cpp), classification
// (taskmap_classify.cpp) and the text of its provenance metadata (taskmap_provenance.cpp).
// Internal to hcpp_geo.
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cstdint>
#include <ctime>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geo/gdal_support.h"
#include "geo/taskmap_builder.h"

namespace hcpp::geo::taskmap_detail {

using detail::DatasetPtr;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The validity band holds 100 for a valid source pixel and 0 otherwise, so the warper's average
// is the valid share in percent; 255 is its (never used) nodata so every pixel counts.
constexpr std::uint8_t kValidPercent = 100;

// Provenance text (taskmap_provenance.cpp).
std::string number(double v, int precision = 10);
std::string joinNumbers(const std::vector<double>& values);
std::string isoTime(std::time_t t);
void recordFile(std::map<std::string, std::string>& meta, const std::string& key,
                const std::string& path);
std::string lonLatText(LonLat p);

// Rasters (taskmap_raster.cpp).
struct RasterSource {
  std::string what;  // how the user named it, for messages: "ccc.tif" or "--b5 B05.jp2"
  std::string path;
  int band = 1;
  DatasetPtr ds;
  OGRSpatialReference srs;
  double transform[6] = {0, 1, 0, 0, 0, -1};
  int width = 0;
  int height = 0;
};

RasterSource openRaster(const std::string& path, int band, const std::string& what,
                        const std::string& band_option);
// The raster's outline (its pixel edges, densified so a reprojection bends it correctly).
std::unique_ptr<OGRPolygon> footprint(const RasterSource& source);
std::unique_ptr<OGRGeometry> transformed(const OGRGeometry& geometry,
                                         OGRCoordinateTransformation* transform,
                                         const std::string& what);
// The same for a geometry in longitude, latitude degrees (WGS84): on failure the message says
// how the coordinates were read and what they span, since the usual causes are metres in a file
// that does not say its CRS, or latitude first.
std::unique_ptr<OGRGeometry> transformedLonLat(const OGRGeometry& geometry,
                                               OGRCoordinateTransformation* transform,
                                               const std::string& what);

// How stored values become physical ones. Sentinel-2 products store reflectance as integers
// x10000 (often without a scale tag); a scale/offset tag, when present, wins.
struct ValueScaling {
  double scale = 1.0;
  double offset = 0.0;
  bool zero_is_nodata = false;  // Sentinel-2 integer reflectance: 0 means "no data"
};

// A CCC (or any single-value) band: its scale/offset tags, if any, give physical values (NDVI
// stored x250 with scale 0.004), so thresholds and floors are in the units the tags describe.
ValueScaling taggedScaling(GDALRasterBand* band);
// A reflectance band: its tags, or else integers taken as x10000.
ValueScaling reflectanceScaling(GDALRasterBand* band);
// --scale/--offset win over whatever the file says.
ValueScaling withOverrides(ValueScaling scaling, const TaskMapOptions& options);

// The metric grid of the task map.
struct TargetGrid {
  OGRSpatialReference srs;
  std::string definition;  // e.g. "EPSG:32651"
  std::string wkt;
  double min_x = 0, max_y = 0, cell = 20;
  int rows = 0, cols = 0;

  void geoTransform(double out[6]) const {
    out[0] = min_x;
    out[1] = cell;
    out[2] = 0;
    out[3] = max_y;
    out[4] = 0;
    out[5] = -cell;
  }
};

// A MEM dataset over caller-owned buffers (no copy), one band per buffer.
DatasetPtr memDataset(int width, int height, const double transform[6], const std::string& wkt,
                      std::vector<std::pair<void*, GDALDataType>> bands);

// Receives one rectangle of the warped grid: w x h values, row after row, at column x, row y.
using ChunkFn = std::function<void(int x, int y, int w, int h, const float* values)>;

// One band resampled onto the target grid: the mean of the valid source pixels (NaN where there
// are none) and the valid share in percent.
struct WarpedBand {
  std::vector<float> value;
  std::vector<std::uint8_t> valid_percent;
};

// Resamples one band onto the grid with GDAL's warper: the mean of the valid pixels, then the
// valid share by warping the validity mask the same way (average of 0/100). When the source
// turned out to have no invalid pixel at all, the share is only the raster's coverage of each
// cell, which the outline gives without a second pass over the pixels. With `on_chunk` the
// values go to it chunk by chunk (NaN where there are none) and WarpedBand::value stays empty.
WarpedBand warpBand(const RasterSource& source, const ValueScaling& scaling,
                    std::optional<double> nodata, const TargetGrid& grid, Resampling resampling,
                    const ProgressFn& progress, double progress_from, double progress_to,
                    const ChunkFn& on_chunk = {});

// GDAL's virtual file systems (/vsizip/, /vsicurl/...) are asked through GDAL itself.
bool fileExists(const std::string& path);

// Vectors (taskmap_vector.cpp).
using Geometries = std::vector<std::unique_ptr<OGRGeometry>>;

// Every feature geometry of every layer, transformed into `to`. A layer without a CRS is taken
// as WGS84 longitude/latitude, which is what GeoJSON means.
// `one_dataset`: refuse a database file (GeoPackage, SpatiaLite, FileGDB) with more than one
// layer of features, naming them, rather than merge layers that may mean different things (a
// field boundary from a package that also holds buildings). Layers of other formats (KML
// folders, say) are parts of one file's content and are all read.
Geometries readGeometries(const std::string& path, const std::string& what,
                          const OGRSpatialReference& to, bool one_dataset = false);
// The union of the polygons (linearised), or nullptr when there are none.
std::unique_ptr<OGRGeometry> polygonUnion(const Geometries& geometries);
// The geometries burnt into a 0/1 mask of the grid (GDAL's rasterizer).
std::vector<std::uint8_t> rasterize(const std::vector<OGRGeometry*>& geometries,
                                    const TargetGrid& grid, bool all_touched,
                                    const std::string& what);

// Classification (taskmap_classify.cpp).
struct Thresholds {
  std::vector<double> values;  // K+1
  std::string method;
};

void checkThresholds(const std::vector<double>& t, int levels, const std::string& option);

// Level of a value under thresholds t (K+1 values); 0 for non-task. Bins are [t_i, t_i+1): a
// value on a boundary belongs to the higher bin, and the paper's 410000 is priority I.
// Inline: it runs once per cell.
inline int classify(double v, const std::vector<double>& t, bool invert) {
  const int levels = static_cast<int>(t.size()) - 1;
  if (!(v >= t.front()) || v > t.back()) return 0;
  const int bin = static_cast<int>(std::upper_bound(t.begin(), t.end() - 1, v) - t.begin()) - 1;
  return invert ? bin + 1 : levels - bin;
}

// Merges priority patches smaller than min_cells (8-connected) into the level most common on
// their border, or drops them to non-task when no priority cell touches them. Repeated because a
// merge can make a patch big enough or leave another one isolated.
int mergeSmallPatches(std::vector<std::uint8_t>& levels_of, int rows, int cols, int levels,
                      int min_cells);

}  // namespace hcpp::geo::taskmap_detail
