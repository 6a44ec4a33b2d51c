#include "geo/taskmap_builder.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "geo/ccc_raster.h"
#include "geo/export_legs.h"  // kBoundaryMetadataKey
#include "geo/gdal_support.h"
#include "geo/s2_product.h"
#include "geo/station_pads.h"
#include "geo/taskmap_parts.h"
#include "grid/errors.h"
#include "grid/geo_ref.h"

namespace hcpp::geo {

using detail::makeTransform;
using detail::TransformPtr;
// The parts of the build (geo/taskmap_parts.h).
using namespace taskmap_detail;

namespace {

// A station or start given by the user, in the grid's CRS.
struct Place {
  grid::PointXY xy;
  std::string what;             // how the message names it
  std::optional<LonLat> given;  // the coordinates as typed, for the LAT,LON hint
  bool station = true;          // false: the start
};

// How far outside the area a station or start may be and still grow the grid to hold it.
constexpr double kMaxPlaceDistanceM = 1000.0;

// Distance from `p` to the rectangle `e` (0 inside); NaN coordinates are infinitely far.
double distanceOutside(const OGREnvelope& e, grid::PointXY p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::numeric_limits<double>::infinity();
  const double dx = std::max({e.MinX - p.x, 0.0, p.x - e.MaxX});
  const double dy = std::max({e.MinY - p.y, 0.0, p.y - e.MaxY});
  return std::hypot(dx, dy);
}

// The option checks that need no file, made before any is opened because they are cheap.
void checkPlainOptions(const TaskMapOptions& options) {
  if (!(options.cell_size > 0) || !std::isfinite(options.cell_size)) {
    throw InputError("--cell-size " + number(options.cell_size) +
                     ": the cell size must be a positive number of metres, e.g. 20");
  }
  if (options.levels < 1 || options.levels > grid::kMaxLevels) {
    throw InputError("--levels " + std::to_string(options.levels) + ": give 1.." +
                     std::to_string(grid::kMaxLevels) + " priority levels");
  }
  if (!(options.min_valid >= 0 && options.min_valid <= 1)) {
    throw InputError("--min-valid " + number(options.min_valid) + ": give a share in 0..1");
  }
  if (options.min_patch_cells < 0) {
    throw InputError("--min-patch-cells: give 0 (off) or a positive number of cells");
  }
  if (!(options.obstacle_buffer >= 0) || !std::isfinite(options.obstacle_buffer)) {
    throw InputError("--obstacle-buffer: give a safety margin of 0 or more metres");
  }
  if (options.floor && !options.quantiles) {
    // Fixed thresholds carry their own floor (the first value); a second one would be ignored.
    throw InputError("--floor " + number(*options.floor) +
                     ": a floor applies to --quantiles; with --thresholds the first value is the "
                     "non-task floor (or add --quantiles)");
  }
  if (!options.thresholds.empty()) {
    checkThresholds(options.thresholds, options.levels, "--thresholds");
  } else if (!options.quantiles) {
    if (options.index != ChlorophyllIndex::None) {
      throw InputError(std::string("--index ") + indexName(options.index) +
                       ": the paper's CCC thresholds do not fit an index; add --quantiles or "
                       "--thresholds");
    }
    if (options.levels != 3) {
      throw InputError("--levels " + std::to_string(options.levels) +
                       ": the paper's thresholds define 3 levels; add --quantiles or --thresholds "
                       "with " +
                       std::to_string(options.levels + 1) + " values");
    }
  }
}

// Options as the build uses them: CCC from the network is in ug/cm^2, not the paper's unknown
// unit, so its levels come from quantiles (the paper's own method, section 5) unless thresholds
// are given.
TaskMapOptions withIndexDefaults(const TaskMapOptions& given) {
  TaskMapOptions options = given;
  if (given.index == ChlorophyllIndex::CCC && options.thresholds.empty()) options.quantiles = true;
  return options;
}

using NamedBands = std::vector<std::pair<std::string, BandSource>>;  // option name, source

// A band number that the raster's own band descriptions say is another Sentinel-2 band (--b5 3
// on a stack whose band 3 is "B04") would compute another index without a word: refused, with
// the band that is described as the one wanted.
void refuseMisnamedBand(const char* option, const std::string& product, const BandSource& source,
                        const std::map<std::string, int>& described) {
  for (const auto& [name, band] : described) {
    if (band != source.band || name == product) continue;
    const auto wanted = described.find(product);
    throw InputError(std::string(option) + ": band " + std::to_string(source.band) + " of " +
                     source.path + " is described as " + name + ", not " + product + "; " +
                     (wanted != described.end()
                          ? product + " is band " + std::to_string(wanted->second) + " (or leave " +
                                option + " out to take it from the descriptions)"
                          : "give the band that holds " + product));
  }
}

// A band file named for another Sentinel-2 band (--b5 ..._B04.tif, as BigEarthNet and the SAFE
// products name theirs) would compute another index without a word: refused. Names with no
// band, or with several (a stack), are not judged.
void refuseMisnamedFile(const char* option, const std::string& product, const BandSource& source) {
  if (source.band != 1) return;  // a band of a stack: the stack's name says nothing of it
  const std::string named = bandNamedInFileName(source.path);
  if (!named.empty() && named != product) {
    throw InputError(std::string(option) + " " + source.path + ": the file is named for " + named +
                     ", not " + product + "; give the " + product + " file");
  }
}

// The bands the value is made from, named by their option: the messages and the source_* keys
// of the provenance name them so.
NamedBands wantedBands(const TaskMapOptions& options) {
  NamedBands wanted;
  if (options.index == ChlorophyllIndex::CCC) {
    // Opened, checked and evaluated at the bands' own resolution, once the AOI is known.
    return cccBandSources(options);
  }
  if (options.index == ChlorophyllIndex::None) {
    if (options.input.empty()) throw InputError("INPUT: give the CCC raster to classify");
    wanted.push_back({"INPUT", {options.input, options.band}});
    return wanted;
  }
  struct Needed {
    const char* option;
    const char* product;  // the band's name in a stack's band descriptions
    const BandSource* source;
  };
  const std::vector<Needed> needed = [&]() -> std::vector<Needed> {
    switch (options.index) {
      case ChlorophyllIndex::CIRedEdge:
      case ChlorophyllIndex::NDRE:
        return {{"--b5", "B05", &options.b5}, {"--b8a", "B8A", &options.b8a}};
      case ChlorophyllIndex::NDVI:
        return {{"--b4", "B04", &options.b4}, {"--b8", "B08", &options.b8}};
      case ChlorophyllIndex::MTCI:
        return {{"--b4", "B04", &options.b4},
                {"--b5", "B05", &options.b5},
                {"--b6", "B06", &options.b6}};
      case ChlorophyllIndex::None:
      case ChlorophyllIndex::CCC:
        break;
    }
    return {};
  }();
  // A stack as INPUT: a band not given by number is the one its description names.
  // A folder of one file per band as INPUT: a band not given is the file named for it.
  std::map<std::string, int> described;
  std::map<std::string, std::string> in_folder = safeBandFiles20m(options.input);
  const bool safe_input = !in_folder.empty();
  if (!safe_input) {
    std::vector<std::string> not_given;  // the bands the folder is asked for
    for (const Needed& n : needed) {
      if (n.source->empty()) not_given.push_back(n.product);
    }
    in_folder = bandFilesInFolder(options.input, not_given);
  }
  std::error_code folder_ec;
  if (in_folder.empty() && !options.input.empty()) described = describedBands(options.input);
  for (const Needed& n : needed) {
    BandSource source = *n.source;
    if (source.empty() && described.count(n.product)) {
      source = {options.input, described[n.product]};
    }
    if (source.empty() && in_folder.count(n.product)) source = {in_folder.at(n.product), 1};
    // INPUT one band's file, named for it.
    if (source.empty() && !options.input.empty() &&
        bandNamedInFileName(options.input) == n.product &&
        !std::filesystem::is_directory(options.input, folder_ec)) {
      source = {options.input, 1};
    }
    if (source.empty() && std::filesystem::is_directory(options.input, folder_ec)) {
      const std::string product = n.product, option = n.option;
      throw InputError(options.input +
                       (safe_input
                            ? ": the SAFE product's 20 m bands (R20m) hold no " + product +
                                  "; give " + option + " FILE (e.g. its R10m band file)"
                            : ": no file in the folder is named for " + product + " (such as ..._" +
                                  product + ".tif); give " + option + " FILE"));
    }
    if (source.empty()) {
      std::string list;
      for (const Needed& m : needed) list += std::string(list.empty() ? "" : " ") + m.option;
      throw InputError(std::string("--index ") + indexName(options.index) + " needs " + list +
                       "; " + n.option +
                       " is missing (a file, FILE:BAND of a stack, or a band number of INPUT; "
                       "or an INPUT whose band descriptions name it, " +
                       n.product + ")");
    }
    refuseMisnamedBand(n.option, n.product, source,
                       source.path == options.input ? described : describedBands(source.path));
    refuseMisnamedFile(n.option, n.product, source);
    wanted.push_back({n.option, source});
  }
  return wanted;
}

std::vector<RasterSource> openRasters(const NamedBands& wanted) {
  std::vector<RasterSource> rasters;
  for (const auto& [name, source] : wanted) {
    const bool is_input = name == "INPUT";
    rasters.push_back(openRaster(source.path, source.band,
                                 is_input ? source.path : name + " " + source.path,
                                 is_input ? "--band" : name + " FILE:"));
  }
  return rasters;
}

// The field boundary in WGS84, where the CRS is chosen; null without --aoi.
std::unique_ptr<OGRGeometry> readAoiWgs84(const TaskMapOptions& options,
                                          const OGRSpatialReference& wgs84) {
  if (options.aoi.empty()) return nullptr;
  Geometries geometries = readGeometries(options.aoi, options.aoi, wgs84, /*one_dataset=*/true);
  std::unique_ptr<OGRGeometry> aoi_wgs84 = polygonUnion(geometries);
  if (!aoi_wgs84) {
    throw InputError(options.aoi +
                     ": the field boundary has no polygons; give a polygon "
                     "layer (points and lines cannot bound a field)");
  }
  return aoi_wgs84;
}

// Computed CCC standing in for the input raster. The dataset stays over `ccc.values`, so `ccc`
// must outlive the returned source.
RasterSource cccAsRaster(CccRaster& ccc, const std::string& path, bool has_aoi) {
  RasterSource source;
  source.what = "--index ccc";
  source.path = path;
  source.ds = std::move(ccc.ds);
  const OGRSpatialReference* srs = source.ds->GetSpatialRef();
  source.srs = *srs;
  source.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  source.ds->GetGeoTransform(source.transform);
  source.width = source.ds->GetRasterXSize();
  source.height = source.ds->GetRasterYSize();
  if (!ccc.metadata.count("ccc_min")) {  // no pixel with a value
    throw InputError("--index ccc: no pixel" + std::string(has_aoi ? " in the AOI" : "") +
                     " has a valid CCC (" + ccc.metadata["ccc_invalid_pixels"] +
                     " invalid: outside the network's definition domain, clouds or no "
                     "data); check the bands, their scaling (--scale/--offset) and the angles");
  }
  return source;
}

// The envelope, in WGS84, of the AOI or else of the rasters' common footprint. The footprints
// are transformed even with an AOI, so that a raster whose CRS cannot reach WGS84 is refused.
OGREnvelope areaEnvelopeWgs84(const std::vector<RasterSource>& rasters,
                              const OGRGeometry* aoi_wgs84, const OGRSpatialReference& wgs84) {
  std::unique_ptr<OGRGeometry> footprint_wgs84;
  for (const RasterSource& r : rasters) {
    TransformPtr to_wgs84 = makeTransform(r.srs, wgs84);
    if (!to_wgs84) throw InputError(r.what + ": its CRS cannot be transformed to WGS84");
    auto outline = transformed(*footprint(r), to_wgs84.get(), r.what);
    footprint_wgs84 =
        footprint_wgs84 ? std::unique_ptr<OGRGeometry>(footprint_wgs84->Intersection(outline.get()))
                        : std::move(outline);
  }
  const OGRGeometry& area_wgs84 = aoi_wgs84 ? *aoi_wgs84 : *footprint_wgs84;
  OGREnvelope area_envelope;
  area_wgs84.getEnvelope(&area_envelope);
  return area_envelope;
}

}  // namespace

std::string taskMapCrsWkt(const std::string& definition, const std::string& what) {
  const std::string wkt = grid::crsToWkt(definition, what);
  OGRSpatialReference srs;
  srs.importFromWkt(wkt.c_str());
  if (!srs.IsProjected() || std::abs(srs.GetLinearUnits() - 1.0) > 1e-9) {
    throw InputError(what + " " + definition +
                     ": the task map needs a projected CRS in metres (a UTM zone); use auto");
  }
  return wkt;
}

namespace {

// The grid's CRS and cell size; its extent is set once the area and the places are known.
TargetGrid metricGridCrs(const TaskMapOptions& options, const OGREnvelope& area_envelope) {
  TargetGrid grid;
  grid.cell = options.cell_size;
  if (options.crs == "auto") {
    const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
    const double lat = (area_envelope.MinY + area_envelope.MaxY) / 2;
    grid.definition = "EPSG:" + std::to_string(utmEpsgFor(lon, lat));
  } else {
    grid.definition = options.crs;
  }
  grid.wkt = taskMapCrsWkt(grid.definition, "--crs (taskmap.crs)");
  grid.srs.importFromWkt(grid.wkt.c_str());
  grid.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return grid;
}

// A grid metre must be a ground metre at the field: cells are flown as swath-wide passes and
// sprayed by the hectare, so a CRS whose scale is off there (Web Mercator at 45 degrees: 1.41)
// would space passes and dose litres by that factor. The scale is measured along both axes over
// a short step at the area's centre, against the ellipsoid's radii of curvature there.
void refuseDistortedGrid(const TargetGrid& grid, const OGREnvelope& area_envelope) {
  const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
  const double lat = (area_envelope.MinY + area_envelope.MaxY) / 2;
  const TransformPtr to_grid = makeTransform(detail::wgs84LonLat(), grid.srs);
  if (!to_grid) return;           // the area's transform refuses such a CRS later, by file
  constexpr double kStep = 1e-3;  // degrees: about 100 m
  double x[3] = {lon, lon + kStep, lon}, y[3] = {lat, lat, lat + kStep};
  if (!to_grid->Transform(3, x, y)) return;
  constexpr double kA = 6378137.0, kE2 = 6.69437999014e-3;  // WGS84
  constexpr double kRadians = 3.14159265358979323846 / 180.0;
  const double phi = lat * kRadians;
  const double w = std::sqrt(1 - kE2 * std::sin(phi) * std::sin(phi));
  const double east_m = kA / w * std::cos(phi) * kStep * kRadians;
  const double north_m = kA * (1 - kE2) / (w * w * w) * kStep * kRadians;
  const double scale_east = std::hypot(x[1] - x[0], y[1] - y[0]) / east_m;
  const double scale_north = std::hypot(x[2] - x[0], y[2] - y[0]) / north_m;
  const double worst =
      std::abs(scale_east - 1) > std::abs(scale_north - 1) ? scale_east : scale_north;
  if (std::abs(worst - 1) <= 0.02) return;
  char scale[32];
  std::snprintf(scale, sizeof scale, "%.3f", worst);
  throw InputError("--crs " + grid.definition + ": at the field one ground metre spans " + scale +
                   " grid metres, so cells, pass spacing, hectares and litres would be off " +
                   "by " + number(std::round(std::abs(worst - 1) * 1000) / 10) +
                   " %; use --crs auto (the field's UTM zone) or a CRS true to scale within 2 % " +
                   "at the field");
}

// A UTM zone far from the area distorts distances and areas (a 125 E field in zone 1 comes out
// at twice its width): accepted, since it may be the farm's convention, but said.
std::optional<std::string> distantZoneWarning(const TargetGrid& grid,
                                              const OGREnvelope& area_envelope) {
  int north = 0;
  const int zone = grid.srs.GetUTMZone(&north);
  const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
  const int area_zone = utmEpsgFor(lon, 0.0) - 32600;
  const int apart = std::min(std::abs(zone - area_zone), 60 - std::abs(zone - area_zone));
  if (zone != 0 && apart > 2) {
    return "--crs " + grid.definition + " is UTM zone " + std::to_string(zone) + ", " +
           std::to_string(apart) + " zones from the area's zone " + std::to_string(area_zone) +
           "; distances and areas will be distorted (use --crs auto)";
  }
  return std::nullopt;
}

// The area in the grid's CRS.
struct AreaInGrid {
  std::unique_ptr<OGRGeometry> aoi;  // null without --aoi
  OGREnvelope extent;                // of the AOI, or else of the rasters' common footprint
};

AreaInGrid areaInGrid(const TaskMapOptions& options, const std::vector<RasterSource>& rasters,
                      const OGRGeometry* aoi_wgs84, OGRCoordinateTransformation* wgs84_to_grid,
                      const TargetGrid& grid) {
  AreaInGrid area;
  if (aoi_wgs84) area.aoi = transformedLonLat(*aoi_wgs84, wgs84_to_grid, options.aoi);
  std::unique_ptr<OGRGeometry> raster_area;
  for (const RasterSource& r : rasters) {
    TransformPtr to_grid = makeTransform(r.srs, grid.srs);
    auto outline = transformed(*footprint(r), to_grid.get(), r.what);
    raster_area = raster_area
                      ? std::unique_ptr<OGRGeometry>(raster_area->Intersection(outline.get()))
                      : std::move(outline);
  }
  if (area.aoi && !area.aoi->Intersects(raster_area.get())) {
    throw InputError(options.aoi + ": the field boundary does not overlap the raster " +
                     rasters.front().what + "; check that they cover the same place");
  }
  (area.aoi ? area.aoi.get() : raster_area.get())->getEnvelope(&area.extent);
  const double width_m = area.extent.MaxX - area.extent.MinX;
  const double height_m = area.extent.MaxY - area.extent.MinY;
  if (grid.cell > width_m || grid.cell > height_m) {
    throw InputError("--cell-size " + number(grid.cell) + ": larger than the area (" +
                     number(std::round(width_m)) + " m x " + number(std::round(height_m)) +
                     " m); choose a smaller cell size");
  }
  return area;
}

// NaN when the point cannot be transformed, which every later check takes as far away.
grid::PointXY projectedPoint(OGRCoordinateTransformation* wgs84_to_grid, LonLat p) {
  double x = p.lon, y = p.lat;
  if (!wgs84_to_grid->Transform(1, &x, &y)) return grid::PointXY{NAN, NAN};
  return grid::PointXY{x, y};
}

// Stations (from the files, then --station) and the start, in the grid's CRS.
std::vector<Place> readPlaces(const TaskMapOptions& options, const OGRSpatialReference& grid_srs,
                              OGRCoordinateTransformation* wgs84_to_grid) {
  std::vector<Place> places;
  for (const std::string& path : options.station_files) {
    int points = 0;
    for (const auto& g : readGeometries(path, path, grid_srs, /*one_dataset=*/true)) {
      std::vector<const OGRPoint*> found;
      if (wkbFlatten(g->getGeometryType()) == wkbPoint) {
        found.push_back(g->toPoint());
      } else if (wkbFlatten(g->getGeometryType()) == wkbMultiPoint) {
        for (const OGRGeometry* part : *g->toMultiPoint()) found.push_back(part->toPoint());
      }
      for (const OGRPoint* point : found) {
        ++points;
        places.push_back({{point->getX(), point->getY()},
                          path + ": station " + std::to_string(points),
                          std::nullopt,
                          true});
      }
    }
    if (points == 0) {
      throw InputError(path + ": no points in the charging-station file; give a point layer");
    }
  }
  for (LonLat p : options.stations) {
    places.push_back({projectedPoint(wgs84_to_grid, p), "--station " + lonLatText(p), p, true});
  }
  if (options.start) {
    places.push_back({projectedPoint(wgs84_to_grid, *options.start),
                      "--start " + lonLatText(*options.start), *options.start, false});
  }
  return places;
}

// A station or start a little outside the area (a farm track beside the field, a yard across
// the road) grows the grid to hold it, with non-task cells between; one farther away is refused
// later, as a likely mistake (a swapped LAT,LON, another field).
OGREnvelope extentHoldingPlaces(const OGREnvelope& area_extent, const std::vector<Place>& places) {
  OGREnvelope extent = area_extent;
  for (const Place& place : places) {
    if (distanceOutside(area_extent, place.xy) <= kMaxPlaceDistanceM) {
      // A little round the point, so that one lying exactly on a cell line beyond the area gets
      // the cell it falls in (rows and columns count down and right from the edge).
      constexpr double kMargin = 0.01;  // metres
      extent.Merge(place.xy.x - kMargin, place.xy.y - kMargin);
      extent.Merge(place.xy.x + kMargin, place.xy.y + kMargin);
    }
  }
  return extent;
}

// Snaps the extent outwards to whole cells. The tolerance keeps an edge that lies on a cell
// multiple (an AOI drawn on the grid) from gaining an empty row through rounding in the
// reprojection.
void snapToCells(TargetGrid& grid, const OGREnvelope& extent) {
  const double snap = 1e-6;
  grid.min_x = std::floor(extent.MinX / grid.cell + snap) * grid.cell;
  grid.max_y = std::ceil(extent.MaxY / grid.cell - snap) * grid.cell;
  grid.cols = static_cast<int>(std::llround(
      (std::ceil(extent.MaxX / grid.cell - snap) * grid.cell - grid.min_x) / grid.cell));
  grid.rows = static_cast<int>(std::llround(
      (grid.max_y - std::floor(extent.MinY / grid.cell + snap) * grid.cell) / grid.cell));
  if (static_cast<double>(grid.rows) * grid.cols > 4.0e8) {
    throw InputError("--cell-size " + number(grid.cell) + ": the grid would have " +
                     std::to_string(grid.rows) + " x " + std::to_string(grid.cols) +
                     " cells; choose a larger cell size or a smaller --aoi");
  }
}

std::size_t cellCount(const TargetGrid& grid) {
  return static_cast<std::size_t>(grid.rows) * grid.cols;
}

// The thresholds when the data does not decide them (empty with --quantiles): known before the
// warp, they let a single band be classified chunk by chunk as the warper writes it, so that no
// whole-grid float raster is ever kept.
Thresholds fixedThresholds(const TaskMapOptions& options) {
  Thresholds thresholds;
  if (options.quantiles) return thresholds;
  if (!options.thresholds.empty()) {
    thresholds.values = options.thresholds;
    thresholds.method = "given (--thresholds)";
  } else {
    thresholds.values = paperThresholds();
    thresholds.method = "paper CCC thresholds (Fu et al. 2025, section 2.1)";
  }
  return thresholds;
}

// Each cell's level (0 for non-task) by its value alone, or kNoValue where the value is NaN
// (no valid pixel, or an index that is undefined there); the valid share and the AOI are
// applied afterwards.
constexpr std::uint8_t kNoValue = 0xff;

std::uint8_t levelOfValue(float v, const Thresholds& thresholds, bool invert) {
  return std::isfinite(v) ? static_cast<std::uint8_t>(classify(v, thresholds.values, invert))
                          : kNoValue;
}

// The grid's cells after the warp: either their levels already (classified chunk by chunk) or
// their values, with the valid share of each.
struct CellValues {
  std::vector<std::uint8_t> level_of;
  std::vector<std::uint8_t> valid_percent;
  std::vector<float> value;
};

CellValues classifiedWhileWarping(const TaskMapOptions& options, const RasterSource& r,
                                  const TargetGrid& grid, const Thresholds& thresholds,
                                  const ProgressFn& progress) {
  const bool ccc_index = options.index == ChlorophyllIndex::CCC;
  CellValues cells;
  // Chunks the warper skips (no source pixel in them) are never written: they stay kNoValue.
  cells.level_of.assign(cellCount(grid), kNoValue);
  const ChunkFn classify_chunk = [&](int x, int y, int w, int h, const float* values) {
    for (int row = 0; row < h; ++row) {
      std::uint8_t* out = cells.level_of.data() + static_cast<std::size_t>(y + row) * grid.cols + x;
      const float* in = values + static_cast<std::size_t>(row) * w;
      for (int c = 0; c < w; ++c) out[c] = levelOfValue(in[c], thresholds, options.invert);
    }
  };
  // Computed CCC is already physical, with NaN for invalid pixels: --scale, --offset and
  // --nodata were the bands'.
  cells.valid_percent =
      warpBand(r,
               ccc_index ? ValueScaling{}
                         : withOverrides(taggedScaling(r.ds->GetRasterBand(r.band)), options),
               ccc_index ? std::nullopt : options.nodata, grid, options.resampling, progress, 0.05,
               0.85, classify_chunk)
          .valid_percent;
  return cells;
}

// The index from the warped bands of one cell, in the order wantedBands() lists them.
double indexValue(ChlorophyllIndex index, const std::vector<WarpedBand>& warped, std::size_t c) {
  auto band = [&](std::size_t k) { return static_cast<double>(warped[k].value[c]); };
  switch (index) {
    case ChlorophyllIndex::CIRedEdge:
      return band(1) / band(0) - 1.0;
    case ChlorophyllIndex::NDRE:
      return (band(1) - band(0)) / (band(1) + band(0));
    case ChlorophyllIndex::NDVI:
      return (band(1) - band(0)) / (band(1) + band(0));
    case ChlorophyllIndex::MTCI:
      return (band(2) - band(1)) / (band(1) - band(0));
    case ChlorophyllIndex::None:
    case ChlorophyllIndex::CCC:
      break;
  }
  return NAN;
}

// Every band warped onto the grid, then one value per cell; a cell is as valid as its least
// valid band.
CellValues warpedValues(const TaskMapOptions& options, const std::vector<RasterSource>& rasters,
                        const TargetGrid& grid, const ProgressFn& progress) {
  const bool ccc_index = options.index == ChlorophyllIndex::CCC;
  const bool single_value = options.index == ChlorophyllIndex::None || ccc_index;
  std::vector<WarpedBand> warped;
  for (std::size_t i = 0; i < rasters.size(); ++i) {
    const RasterSource& r = rasters[i];
    const ValueScaling scaling =
        ccc_index ? ValueScaling{}
                  : withOverrides(options.index == ChlorophyllIndex::None
                                      ? taggedScaling(r.ds->GetRasterBand(r.band))
                                      : reflectanceScaling(r.ds->GetRasterBand(r.band)),
                                  options);
    const double from = 0.05 + 0.8 * i / rasters.size();
    const double to = 0.05 + 0.8 * (i + 1) / rasters.size();
    warped.push_back(warpBand(r, scaling, ccc_index ? std::nullopt : options.nodata, grid,
                              options.resampling, progress, from, to));
  }
  CellValues cells;
  if (single_value) {
    cells.value = std::move(warped[0].value);
    cells.valid_percent = std::move(warped[0].valid_percent);
    return cells;
  }
  const std::size_t count = cellCount(grid);
  cells.value.assign(count, kNaN);
  cells.valid_percent.assign(count, 0);
  for (std::size_t c = 0; c < count; ++c) {
    std::uint8_t share = 255;
    for (const WarpedBand& w : warped) share = std::min(share, w.valid_percent[c]);
    cells.valid_percent[c] = share;
    const double v = indexValue(options.index, warped, c);
    cells.value[c] = std::isfinite(v) ? static_cast<float>(v) : kNaN;
  }
  return cells;
}

// A single value with known thresholds is classified as it is warped; anything else (several
// bands, or quantiles that need every value first) is kept as values.
CellValues warpOntoGrid(const TaskMapOptions& options, const std::vector<RasterSource>& rasters,
                        const TargetGrid& grid, const Thresholds& thresholds,
                        const ProgressFn& progress) {
  const bool single_value =
      options.index == ChlorophyllIndex::None || options.index == ChlorophyllIndex::CCC;
  if (single_value && !options.quantiles) {
    return classifiedWhileWarping(options, rasters.front(), grid, thresholds, progress);
  }
  return warpedValues(options, rasters, grid, progress);
}

double minValidPercent(const TaskMapOptions& options) {
  return options.min_valid * 100.0 - 1e-9;
}

struct DataThresholds {
  Thresholds thresholds;
  std::string warning;  // empty unless the classes look like noise
};

// A cell whose value classifies: a finite value from enough valid pixels, inside the AOI when
// `inside` is not empty.
bool usableCell(const TaskMapOptions& options, const CellValues& cells,
                const std::vector<std::uint8_t>& inside, std::size_t c) {
  return std::isfinite(cells.value[c]) && cells.valid_percent[c] >= minValidPercent(options) &&
         (inside.empty() || inside[c]);
}

// Quantile levels rank any field, a bare one too: where the index says there is hardly any green
// canopy, the priorities would be noise over soil. The limits are the field medians below which
// no crop in leaf falls: summer farmland (the BigEarthNet L2A patches in ../shared/realdata) has
// median NDVI 0.72-0.87, NDRE 0.49-0.65, CIred-edge 1.9-3.7 and SL2P CCC terciles from 56
// ug/cm^2 up, where a February L1C scene of the same data folder has NDVI 0.19, NDRE 0.20, CIred-
// edge 0.49. CCC: bare soil's LAI below 0.3 times a leaf's 30-40 ug/cm^2 stays under about 12.
// MTCI is left out, as over soil its ratio of small differences can take any value.
std::string sparseCanopyWarning(const TaskMapOptions& options, const CellValues& cells,
                                const std::vector<std::uint8_t>& inside) {
  double limit = 0;
  const char* crop_range = "";
  switch (options.index) {
    case ChlorophyllIndex::NDVI:
      limit = 0.3, crop_range = "0.5-0.9";
      break;
    case ChlorophyllIndex::NDRE:
      limit = 0.25, crop_range = "0.4-0.7";
      break;
    case ChlorophyllIndex::CIRedEdge:
      limit = 0.65, crop_range = "1.5-4";
      break;
    case ChlorophyllIndex::CCC:
      limit = 20, crop_range = "50-300 ug/cm^2";
      break;
    default:
      return "";
  }
  std::vector<float> values;
  for (std::size_t c = 0; c < cells.value.size(); ++c) {
    if (usableCell(options, cells, inside, c)) values.push_back(cells.value[c]);
  }
  if (values.empty()) return "";
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  char median[32];
  std::snprintf(median, sizeof median, options.index == ChlorophyllIndex::CCC ? "%.0f" : "%.2f",
                static_cast<double>(*middle));
  // CIred-edge far above any crop's is a band mix-up, most likely red (B04) as the red edge:
  // B8A / B04 - 1 over green crop is 5-15. The densest canopy of the patches stays under 4.
  if (options.index == ChlorophyllIndex::CIRedEdge && *middle > 8) {
    return std::string("the field's median ") + indexName(options.index) + " is " + median +
           ", far above what a crop gives (" + crop_range +
           "): check that --b5 is the red-edge band B05 (705 nm) and --b8a the narrow NIR B8A";
  }
  if (*middle >= limit) return "";
  return std::string("the field's median ") + indexName(options.index) + " is " + median +
         " (a crop in leaf gives " + crop_range +
         "): little green canopy (bare soil, stubble, winter or haze), so the levels rank noise, " +
         "not crop need; check the image date and the --aoi";
}

// Equal-count quantiles of the usable cells (enough valid pixels, inside the AOI when `inside`
// is not empty). The cells cropped away later are all NaN or outside the AOI, so they would not
// count here either.
DataThresholds quantileThresholds(const TaskMapOptions& options, const CellValues& cells,
                                  const std::vector<std::uint8_t>& inside, const TargetGrid& grid,
                                  const std::string& source_what) {
  const std::vector<float>& value = cells.value;
  auto usable = [&](std::size_t c) { return usableCell(options, cells, inside, c); };
  DataThresholds result;
  Thresholds& thresholds = result.thresholds;
  // No --floor means no floor: every valid cell is a task cell. The paper's CCC floor would
  // be in another unit than an index or a rescaled band, and naming a floor the user never
  // gave in an error helps nobody.
  const double floor = options.floor                 ? *options.floor
                       : !options.thresholds.empty() ? options.thresholds.front()
                                                     : -kInf;
  const double cap = options.thresholds.empty() ? kInf : options.thresholds.back();
  std::vector<float> above;
  for (std::size_t c = 0; c < cellCount(grid); ++c) {
    if (usable(c) && value[c] >= floor && value[c] <= cap) above.push_back(value[c]);
  }
  if (above.empty()) {
    throw InputError(std::isfinite(floor) ? "--floor " + number(floor) +
                                                ": no cell reaches the non-task floor; lower "
                                                "--floor or check the input"
                                          : source_what +
                                                ": no valid cell to classify; check the input "
                                                "and --nodata");
  }
  thresholds.values.push_back(floor);
  for (int k = 1; k < options.levels; ++k) {
    const std::size_t at = above.size() * k / options.levels;
    std::nth_element(above.begin(), above.begin() + at, above.end());
    thresholds.values.push_back(above[at]);
  }
  thresholds.values.push_back(cap);
  // Heavily tied data can repeat a quantile; nudge it up so the bins stay well-formed.
  for (std::size_t i = 1; i + 1 < thresholds.values.size(); ++i) {
    if (!(thresholds.values[i] > thresholds.values[i - 1])) {
      thresholds.values[i] = std::nextafter(static_cast<float>(thresholds.values[i - 1]), kInf);
    }
  }
  thresholds.method =
      "equal-count quantiles of " + std::to_string(above.size()) +
      (std::isfinite(floor) ? " cells at or above the floor"
                            : " valid cells (no --floor: every valid cell is a task cell)");
  // Classes whose boundaries lie closer than a few percent of the values' spread are noise,
  // not crop: say so rather than plan priorities on them. The spread is that of the middle 96 %:
  // a ratio index (MTCI divides by B5 - B4) has outliers that would make any class look narrow.
  const auto percentile = [&above](double share) {
    const auto at = above.begin() + static_cast<std::ptrdiff_t>(share * (above.size() - 1));
    std::nth_element(above.begin(), at, above.end());
    return static_cast<double>(*at);
  };
  const double spread = percentile(0.98) - percentile(0.02);
  for (std::size_t i = 1; i + 2 < thresholds.values.size(); ++i) {
    const double gap = thresholds.values[i + 1] - thresholds.values[i];
    if (spread > 0 && gap < 0.02 * spread) {
      // Values in [t_i, t_i+1) are bin i from the lowest, the level classify() gives them.
      const int level =
          options.invert ? static_cast<int>(i) + 1 : options.levels - static_cast<int>(i);
      // The bounds with enough digits to tell them apart (CCC bounds are in the 100 000s).
      const double larger =
          std::max(std::abs(thresholds.values[i]), std::abs(thresholds.values[i + 1]));
      const int bound_digits =
          gap > 0 ? std::clamp(3 + static_cast<int>(std::ceil(std::log10(larger / gap))), 3, 17)
                  : 10;
      result.warning = "level " + std::to_string(level) + " spans only " + number(gap, 3) + " (" +
                       number(100.0 * gap / spread, 3) +
                       " % of the range of the middle 96 % of values, from " +
                       number(thresholds.values[i], bound_digits) + " to " +
                       number(thresholds.values[i + 1], bound_digits) +
                       "): the classes may be noise; use fewer --levels or fixed --thresholds";
      break;
    }
  }
  return result;
}

std::vector<std::uint8_t> levelsOfValues(const std::vector<float>& value,
                                         const Thresholds& thresholds, bool invert) {
  std::vector<std::uint8_t> level_of(value.size());
  for (std::size_t c = 0; c < value.size(); ++c) {
    level_of[c] = levelOfValue(value[c], thresholds, invert);
  }
  return level_of;
}

// Rows and columns to keep, inclusive.
struct CellBounds {
  int top = 0, bottom = 0, left = 0, right = 0;
};

// Without an AOI the extent is that of the valid data, so the rows and columns with no value
// are trimmed; the stations and the start that grew the grid stay in it.
CellBounds boundsToKeep(const std::vector<std::uint8_t>& level_of,
                        const std::vector<std::uint8_t>& inside, const TargetGrid& grid,
                        const std::vector<Place>& places, const std::string& source_what) {
  int top = grid.rows, bottom = -1, left = grid.cols, right = -1;
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = level_of.data() + static_cast<std::size_t>(r) * grid.cols;
    const std::uint8_t* row_inside =
        inside.empty() ? nullptr : inside.data() + static_cast<std::size_t>(r) * grid.cols;
    int first = -1, last = -1;
    for (int c = 0; c < grid.cols; ++c) {
      if (row[c] == kNoValue || (row_inside && !row_inside[c])) continue;
      if (first < 0) first = c;
      last = c;
    }
    if (first < 0) continue;
    top = std::min(top, r), bottom = std::max(bottom, r);
    left = std::min(left, first), right = std::max(right, last);
  }
  if (bottom < 0) {
    throw InputError(source_what +
                     ": every pixel in the area is nodata (nodata value, "
                     "NaN or inf); check --band, --nodata and --aoi");
  }
  for (const Place& place : places) {
    const double col = std::floor((place.xy.x - grid.min_x) / grid.cell);
    const double row = std::floor((grid.max_y - place.xy.y) / grid.cell);
    if (!(row >= 0 && row < grid.rows && col >= 0 && col < grid.cols)) continue;
    top = std::min(top, int(row)), bottom = std::max(bottom, int(row));
    left = std::min(left, int(col)), right = std::max(right, int(col));
  }
  return {top, bottom, left, right};
}

// A level only where the share of valid pixels is enough, inside the AOI; non-task elsewhere.
// The share of the field (the AOI's cells) with no usable value: outside the raster, nodata,
// masked clouds, or outside the CCC model's domain. Those cells become non-task, so a route over
// the rest is complete while part of the field is never sprayed: said when it is over 5 %.
std::string unimagedShareWarning(const std::vector<std::uint8_t>& level_of,
                                 const std::vector<std::uint8_t>& valid_percent,
                                 const std::vector<std::uint8_t>& inside,
                                 const TaskMapOptions& options, const TargetGrid& grid) {
  if (inside.empty()) return "";
  const double min_percent = minValidPercent(options);
  long field = 0, unusable = 0;
  for (std::size_t c = 0; c < level_of.size(); ++c) {
    if (!inside[c]) continue;
    ++field;
    unusable += level_of[c] == kNoValue || valid_percent[c] < min_percent;
  }
  if (field == 0 || unusable * 20 <= field) return "";
  char share[64];
  std::snprintf(share, sizeof share, "%.1f %% of the field (%.2f ha)", 100.0 * unusable / field,
                unusable * grid.cell * grid.cell / 10000.0);
  return std::string(share) +
         " has no usable value (outside the raster, nodata, masked or below --min-valid" +
         (options.index != ChlorophyllIndex::CCC ? ""
          : options.ccc_keep_out_of_domain       ? ", or beyond the CCC model's extreme cases"
                                                 : ", or outside the CCC model's domain: see "
                                                   "--ccc-domain keep") +
         "): it is left as non-task and will not be sprayed; check that the raster covers the "
         "--aoi";
}

void keepUsableLevels(std::vector<std::uint8_t>& level_of,
                      const std::vector<std::uint8_t>& valid_percent,
                      const std::vector<std::uint8_t>& inside, const TaskMapOptions& options) {
  const double min_percent = minValidPercent(options);
  for (std::size_t c = 0; c < level_of.size(); ++c) {
    const std::uint8_t level = level_of[c];
    level_of[c] =
        level != kNoValue && valid_percent[c] >= min_percent && (inside.empty() || inside[c])
            ? level
            : std::uint8_t{0};
  }
}

void cropToBounds(std::vector<std::uint8_t>& level_of, TargetGrid& grid, const CellBounds& b) {
  if (!(b.top > 0 || b.left > 0 || b.bottom < grid.rows - 1 || b.right < grid.cols - 1)) return;
  const int rows = b.bottom - b.top + 1, cols = b.right - b.left + 1;
  // In place: every row moves to an earlier (or the same) position.
  for (int r = 0; r < rows; ++r) {
    std::memmove(level_of.data() + static_cast<std::size_t>(r) * cols,
                 level_of.data() + static_cast<std::size_t>(r + b.top) * grid.cols + b.left, cols);
  }
  level_of.resize(static_cast<std::size_t>(rows) * cols);
  level_of.shrink_to_fit();
  grid.min_x += b.left * grid.cell;
  grid.max_y -= b.top * grid.cell;
  grid.rows = rows;
  grid.cols = cols;
}

// The cells' levels.
struct Levels {
  std::vector<std::uint8_t> code;  // per cell: its level, 0 for non-task
  Thresholds thresholds;
  std::string quantile_warning;  // empty unless the quantile classes look like noise
  std::string canopy_warning;    // empty unless the index sees hardly any green canopy
  std::string unimaged_warning;  // empty unless much of the field has no usable value
  int merged_patches = 0;
};

std::vector<std::uint8_t> obstacleCells(const TaskMapOptions& options, const TargetGrid& grid,
                                        std::vector<std::string>* warnings);

// Without an AOI, `grid` is cropped to the valid data (and the places that grew it).
Levels classifyCells(const TaskMapOptions& options, CellValues cells, Thresholds thresholds,
                     OGRGeometry* aoi, TargetGrid& grid, const std::vector<Place>& places,
                     const std::string& source_what) {
  Levels levels;
  std::vector<std::uint8_t> inside;  // empty without an AOI
  // Cell centres decide, not all-touched: a cell mostly outside the boundary is not sprayed.
  if (aoi) inside = rasterize({aoi}, grid, false, options.aoi);
  if (options.quantiles) {
    // Equal counts of the cells that will be sprayed: cells the obstacles take (a lake's water
    // ranks lowest of all) are left out of the ranking.
    std::vector<std::uint8_t> ranked = inside;
    if (!options.obstacles.empty()) {
      const std::vector<std::uint8_t> blocked = obstacleCells(options, grid, nullptr);
      if (ranked.empty()) ranked.assign(blocked.size(), 1);
      for (std::size_t c = 0; c < ranked.size(); ++c) ranked[c] = ranked[c] && !blocked[c];
    }
    DataThresholds from_data = quantileThresholds(options, cells, ranked, grid, source_what);
    thresholds = std::move(from_data.thresholds);
    levels.quantile_warning = std::move(from_data.warning);
  }
  if (!cells.value.empty()) levels.canopy_warning = sparseCanopyWarning(options, cells, inside);
  if (cells.level_of.empty()) {
    cells.level_of = levelsOfValues(cells.value, thresholds, options.invert);
    cells.value = {};
  }
  const CellBounds bounds = boundsToKeep(cells.level_of, inside, grid, places, source_what);
  levels.unimaged_warning =
      unimagedShareWarning(cells.level_of, cells.valid_percent, inside, options, grid);
  keepUsableLevels(cells.level_of, cells.valid_percent, inside, options);
  cells.valid_percent = {};
  inside = {};
  if (!aoi) cropToBounds(cells.level_of, grid, bounds);
  if (options.min_patch_cells > 1) {
    levels.merged_patches = mergeSmallPatches(cells.level_of, grid.rows, grid.cols, options.levels,
                                              options.min_patch_cells);
  }
  levels.code = std::move(cells.level_of);
  levels.thresholds = std::move(thresholds);
  return levels;
}

grid::TaskMap emptyTaskMap(const TargetGrid& grid, int levels) {
  grid::TaskMap map(grid.rows, grid.cols, levels);
  map.geo().crs_wkt = grid.wkt;
  map.geo().crs_definition = grid.definition;
  map.geo().origin_x = grid.min_x;
  map.geo().origin_y = grid.max_y;
  map.geo().cell_size = grid.cell;
  return map;
}

// The cells every obstacle file covers (its geometries grown by the buffer, all-touched). A file
// none of whose obstacles touches the grid is most likely the wrong file or in a wrong CRS; with
// `warnings`, a warning per such file is added, since a map without its obstacles would be flown
// through them.
std::vector<std::uint8_t> obstacleCells(const TaskMapOptions& options, const TargetGrid& grid,
                                        std::vector<std::string>* warnings) {
  std::vector<std::uint8_t> blocked(cellCount(grid), 0);
  for (const std::string& path : options.obstacles) {
    // Every layer would be burnt in: a GeoPackage of fields and water would take the fields out.
    Geometries geometries = readGeometries(path, path, grid.srs, /*one_dataset=*/true);
    std::vector<std::unique_ptr<OGRGeometry>> buffered;
    std::vector<OGRGeometry*> burn;
    for (auto& g : geometries) {
      if (options.obstacle_buffer > 0) {
        buffered.emplace_back(g->Buffer(options.obstacle_buffer, 8));
        if (buffered.back()) burn.push_back(buffered.back().get());
      } else {
        burn.push_back(g.get());
      }
    }
    const std::vector<std::uint8_t> mask = rasterize(burn, grid, true, path);
    std::size_t burned = 0;
    for (std::size_t c = 0; c < cellCount(grid); ++c) {
      if (mask[c]) blocked[c] = 1;
      burned += mask[c] != 0;
    }
    if (warnings && burned == 0 && !burn.empty()) {
      // The obstacles themselves (not grown by the buffer) against the grid's rectangle: an
      // envelope of them all would overlap the grid when the obstacles lie round it.
      const double max_x = grid.min_x + grid.cols * grid.cell;
      const double min_y = grid.max_y - grid.rows * grid.cell;
      OGRLinearRing ring;
      ring.addPoint(grid.min_x, min_y);
      ring.addPoint(max_x, min_y);
      ring.addPoint(max_x, grid.max_y);
      ring.addPoint(grid.min_x, grid.max_y);
      ring.closeRings();
      OGRPolygon rectangle;
      rectangle.addRing(&ring);
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& g : geometries) nearest = std::min(nearest, g->Distance(&rectangle));
      warnings->push_back(path + ": none of its " + std::to_string(burn.size()) +
                          " obstacles is on the task map (the nearest part is " +
                          number(std::round(nearest)) + " m away); check the file and its CRS");
    }
  }
  return blocked;
}

// Burns every obstacle file into `code` (obstacleCells' warnings go to `warnings`).
void burnObstacles(std::vector<std::uint8_t>& code, const TaskMapOptions& options,
                   const TargetGrid& grid, std::vector<std::string>& warnings) {
  const std::vector<std::uint8_t> blocked = obstacleCells(options, grid, &warnings);
  for (std::size_t c = 0; c < cellCount(grid); ++c) {
    if (blocked[c]) code[c] = grid::TaskMap::kObstacleCode;
  }
}

// A station or the start takes its cell out of the task area.
void claimPlaceCell(const grid::TaskMap& map, std::vector<std::uint8_t>& code, grid::Cell cell,
                    const std::string& what, const std::string& hint) {
  if (!map.inBounds(cell)) {
    throw InputError(what + ": outside the task-map grid (" + std::to_string(map.rows()) + " x " +
                     std::to_string(map.cols()) + " cells) and more than " +
                     number(kMaxPlaceDistanceM) + " m from the area; place it nearer" + hint);
  }
  if (code[map.index(cell)] == grid::TaskMap::kObstacleCode) {
    throw InputError(what + ": on an obstacle cell (row " + std::to_string(cell.row) + ", col " +
                     std::to_string(cell.col) + "); move it off the obstacle");
  }
  code[map.index(cell)] = 0;
}

// A point given as LAT,LON lands far away; when the swapped pair falls on the grid, say so.
std::string swappedLonLatHint(const grid::TaskMap& map, OGRCoordinateTransformation* wgs84_to_grid,
                              const std::optional<LonLat>& given) {
  if (!given || !(std::abs(given->lon) <= 90.0)) return std::string();
  const LonLat p = *given;
  return map.inBounds(map.geo().cellAt(projectedPoint(wgs84_to_grid, {p.lat, p.lon})))
             ? std::string("; swapped, ") + lonLatText({p.lat, p.lon}) +
                   " is on the grid: give LONGITUDE,LATITUDE"
             : std::string();
}

struct StartCell {
  grid::Cell cell;
  std::string source;  // for the start_source metadata
};

// The cell nearest the centre for which `eligible(index, cell)` holds; ties go to the first
// cell in row order.
template <typename Eligible>
std::optional<grid::Cell> nearestCell(const grid::TaskMap& map, std::size_t cells,
                                      double centre_row, double centre_col, Eligible&& eligible) {
  std::optional<grid::Cell> best;
  double best_d2 = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const grid::Cell cell = map.cellOf(static_cast<int>(c));
    if (!eligible(c, cell)) continue;
    const double d2 = (cell.row - centre_row) * (cell.row - centre_row) +
                      (cell.col - centre_col) * (cell.col - centre_col);
    if (!best || d2 < best_d2 - 1e-9) {
      best = cell;
      best_d2 = d2;
    }
  }
  return best;
}

// No station and no start: the home base is the free (non-task, non-obstacle) cell nearest the
// centre of the task cells (a track or a gap in the crop), so that every sortie starts close to
// its work and a full battery reaches the whole field from it; in a grid of task cells only, the
// grid-edge cell nearest that centre, taken out of the task area (as --start would).
StartCell homeBase(const grid::TaskMap& map, std::vector<std::uint8_t>& code,
                   const TargetGrid& grid) {
  const std::size_t grid_cells = cellCount(grid);
  double sum_row = 0, sum_col = 0, task_cells = 0;
  for (std::size_t c = 0; c < grid_cells; ++c) {
    if (code[c] != 0 && code[c] != grid::TaskMap::kObstacleCode) {
      sum_row += static_cast<double>(c / grid.cols);
      sum_col += static_cast<double>(c % grid.cols);
      ++task_cells;
    }
  }
  const double centre_row = task_cells > 0 ? sum_row / task_cells : 0.0;
  const double centre_col = task_cells > 0 ? sum_col / task_cells : 0.0;
  auto on_edge = [&](grid::Cell cell) {
    return cell.row == 0 || cell.col == 0 || cell.row == grid.rows - 1 || cell.col == grid.cols - 1;
  };
  // Obstacles (lakes, buildings) can cut the ground into parts: the home base goes in the part
  // that holds the most task cells, or a free cell between two lakes could reach none of them.
  cv::Mat flyable(grid.rows, grid.cols, CV_8U);
  for (std::size_t c = 0; c < grid_cells; ++c) {
    flyable.at<std::uint8_t>(static_cast<int>(c / grid.cols), static_cast<int>(c % grid.cols)) =
        code[c] != grid::TaskMap::kObstacleCode ? 255 : 0;
  }
  cv::Mat part;
  const int parts = cv::connectedComponents(flyable, part, 8, CV_32S);
  std::vector<int> task_in_part(static_cast<std::size_t>(parts), 0);
  const auto part_of = [&](std::size_t c) {
    return part.at<int>(static_cast<int>(c / grid.cols), static_cast<int>(c % grid.cols));
  };
  for (std::size_t c = 0; c < grid_cells; ++c) {
    if (code[c] != 0 && code[c] != grid::TaskMap::kObstacleCode) ++task_in_part[part_of(c)];
  }
  // (Label 0 is the obstacles; with no other part, no cell qualifies and the error below says so.)
  const int main_part =
      parts > 1 ? static_cast<int>(std::max_element(task_in_part.begin() + 1, task_in_part.end()) -
                                   task_in_part.begin())
                : 0;
  const bool split = task_in_part[main_part] < task_cells;
  std::optional<grid::Cell> start = nearestCell(
      map, grid_cells, centre_row, centre_col,
      [&](std::size_t c, grid::Cell) { return code[c] == 0 && part_of(c) == main_part; });
  std::string source =
      split ? "home base: the free cell nearest the field's centre in the part of the ground that "
              "obstacles leave the most task cells in (no --start or station)"
            : "home base: the free cell nearest the field's centre (no --start or station)";
  if (!start) {
    start =
        nearestCell(map, grid_cells, centre_row, centre_col, [&](std::size_t c, grid::Cell cell) {
          return on_edge(cell) && code[c] != grid::TaskMap::kObstacleCode &&
                 part_of(c) == main_part;
        });
    source =
        "home base: the grid-edge cell nearest the field's centre, taken out of the task (no "
        "--start or station, and no free cell)";
  }
  if (!start) {
    // The part is fenced in by obstacles off the grid's edge and all crop: its task cell
    // nearest the centre is taken out of the task, as --start there would.
    start = nearestCell(map, grid_cells, centre_row, centre_col, [&](std::size_t c, grid::Cell) {
      return code[c] != grid::TaskMap::kObstacleCode && part_of(c) == main_part && main_part > 0;
    });
    source =
        "home base: the task cell nearest the field's centre, taken out of the task (no --start "
        "or station, and no free or grid-edge cell where obstacles leave the most task cells)";
  }
  if (!start) {
    throw InputError("--obstacles: every cell is an obstacle; there is nothing to plan");
  }
  code[map.index(*start)] = 0;
  return {*start, source};
}

struct PlacedCells {
  StartCell start;
  std::vector<grid::Cell> stations;  // two stations in one cell count once
  std::vector<std::string> merged;   // a warning per station that shares an earlier one's cell
};

// The stations are checked before the start, each with its LAT,LON hint.
PlacedCells placeStationsAndStart(const grid::TaskMap& map, std::vector<std::uint8_t>& code,
                                  const std::vector<Place>& places, const TaskMapOptions& options,
                                  const TargetGrid& grid,
                                  OGRCoordinateTransformation* wgs84_to_grid) {
  std::vector<std::pair<grid::Cell, std::string>> stations;
  std::vector<std::string> hints;  // per station: the LAT,LON hint of a --station
  for (const Place& place : places) {
    if (!place.station) continue;
    stations.push_back({map.geo().cellAt(place.xy), place.what});
    hints.push_back(swappedLonLatHint(map, wgs84_to_grid, place.given));
  }
  PlacedCells placed;
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const auto& [cell, what] = stations[i];
    claimPlaceCell(map, code, cell, what, hints[i]);
    const auto same = std::find(placed.stations.begin(), placed.stations.end(), cell);
    if (same == placed.stations.end()) {
      placed.stations.push_back(cell);
    } else {
      // The stations are numbered by cell from here on (routes, missions, the summary), so the
      // operator must hear that the numbers no longer follow the order given.
      const grid::Cell here = cell;  // a copy: clang 14 captures no structured binding
      const std::size_t first = std::find_if(stations.begin(), stations.end(),
                                             [here](const auto& s) { return s.first == here; }) -
                                stations.begin();
      placed.merged.push_back(what + " is in the same cell as " + stations[first].second +
                              " (row " + std::to_string(cell.row) + ", col " +
                              std::to_string(cell.col) +
                              "): one station there, and the stations after it are numbered one "
                              "lower");
    }
  }
  if (options.start) {
    const std::string what = "--start " + lonLatText(*options.start);
    const grid::Cell start = map.geo().cellAt(projectedPoint(wgs84_to_grid, *options.start));
    claimPlaceCell(map, code, start, what, swappedLonLatHint(map, wgs84_to_grid, options.start));
    placed.start = {start, what};
  } else if (!placed.stations.empty()) {
    placed.start = {placed.stations.front(), "first charging station"};
  } else {
    placed.start = homeBase(map, code, grid);
  }
  return placed;
}

// The codes go into the map only now, after the start and the stations: the map refuses a task
// cell under its start.
void fillTaskMap(grid::TaskMap& map, const std::vector<std::uint8_t>& code,
                 const PlacedCells& placed, const TargetGrid& grid, int levels) {
  map.setStart(placed.start.cell);
  for (grid::Cell s : placed.stations) map.addStation(s);
  std::vector<grid::CellClass> classes(levels + 1);
  for (int k = 1; k <= levels; ++k) classes[k] = grid::CellClass::priority(k);
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = code.data() + static_cast<std::size_t>(r) * grid.cols;
    for (int c = 0; c < grid.cols; ++c) {
      if (row[c] == 0) continue;
      map.set({r, c}, row[c] == grid::TaskMap::kObstacleCode ? grid::CellClass::obstacle()
                                                             : classes[row[c]]);
    }
  }
}

using Metadata = std::map<std::string, std::string>;

// Provenance, part one: the files read and how their values were taken.
void recordSources(Metadata& meta, const TaskMapOptions& options, const NamedBands& wanted,
                   const Metadata& ccc_metadata, const RasterSource& first_raster) {
  if (options.index == ChlorophyllIndex::None) {
    recordFile(meta, "source", options.input);
    meta["source_band"] = std::to_string(options.band);
    meta["value"] = "CCC (band values as stored)";
  } else {
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string key = "source_" + wanted[i].first.substr(2);
      recordFile(meta, key, wanted[i].second.path);
      meta[key + "_band"] = std::to_string(wanted[i].second.band);
    }
    meta["value"] = options.index == ChlorophyllIndex::CCC
                        ? "CCC in ug/cm^2 from L2A reflectance by the SL2P LAI_Cab network (S2 "
                          "Toolbox biophysical processor), per band pixel before resampling"
                        : std::string(indexName(options.index)) +
                              " from reflectance (integers divided by 10000 unless a scale tag "
                              "is set)";
    for (const auto& [key, text] : ccc_metadata) meta[key] = text;
  }
  meta["source_size_px"] =
      std::to_string(first_raster.width) + "x" + std::to_string(first_raster.height);
  if (options.nodata) meta["nodata_override"] = number(*options.nodata);
  if (options.scale) meta["scale_override"] = number(*options.scale);
  if (options.offset) meta["offset_override"] = number(*options.offset);
}

// Provenance, part two: every choice that shaped the grid and its levels.
void recordChoices(Metadata& meta, const TaskMapOptions& options, const TargetGrid& grid,
                   const Thresholds& thresholds, const std::vector<std::string>& warnings,
                   int merged_patches, const OGRGeometry* aoi, const std::string& start_source) {
  meta["crs"] = grid.definition + (options.crs == "auto" ? " (auto: UTM zone of the area)" : "");
  meta["cell_size_m"] = number(grid.cell);
  meta["resampling"] = options.resampling == Resampling::Average    ? "average"
                       : options.resampling == Resampling::Bilinear ? "bilinear"
                                                                    : "nearest";
  meta["levels"] = std::to_string(options.levels);
  meta["thresholds"] = joinNumbers(thresholds.values);
  meta["threshold_method"] = thresholds.method;
  std::string warning_text;
  for (const std::string& w : warnings) warning_text += (warning_text.empty() ? "" : "; ") + w;
  if (!warning_text.empty()) meta["warning"] = warning_text;
  meta["level_order"] =
      options.invert ? "lowest values are level 1 (--invert)" : "highest values are level 1";
  meta["min_valid"] = number(options.min_valid);
  meta["min_patch_cells"] = std::to_string(options.min_patch_cells);
  meta["patches_merged"] = std::to_string(merged_patches);
  if (!options.aoi.empty()) recordFile(meta, "aoi", options.aoi);
  // The boundary itself, in the map's CRS: exports close the sprayer outside it.
  if (aoi) meta[kBoundaryMetadataKey] = aoi->exportToWkt();
  std::string obstacle_files;
  for (const std::string& path : options.obstacles) {
    obstacle_files += (obstacle_files.empty() ? "" : ";") + path;
  }
  if (!obstacle_files.empty()) meta["obstacles"] = obstacle_files;
  meta["obstacle_buffer_m"] = number(options.obstacle_buffer);
  // Where the stations came from, for the operator's summary: files, then --station points.
  std::string station_sources;
  for (const std::string& path : options.station_files) {
    station_sources += (station_sources.empty() ? "" : ";") + path;
  }
  for (const LonLat& p : options.stations) {
    std::ostringstream point;
    point.precision(10);
    point << p.lon << "," << p.lat;
    station_sources += (station_sources.empty() ? "" : ";") + point.str();
  }
  if (!station_sources.empty()) meta["stations"] = station_sources;
  meta["start_source"] = start_source;
}

// Provenance, part three: what came out, per level.
void recordCounts(grid::TaskMap& map, int levels) {
  auto& meta = map.metadata();
  const grid::ClassCounts counts = map.counts();
  for (int k = 1; k <= levels; ++k) {
    meta["cells_level_" + std::to_string(k)] = std::to_string(counts.per_level[k - 1]);
    meta["hectares_level_" + std::to_string(k)] = number(map.hectares(counts.per_level[k - 1]));
  }
  meta["cells_non_task"] = std::to_string(counts.non_task);
  meta["cells_obstacle"] = std::to_string(counts.obstacle);
  meta["hectares_task"] = number(map.hectares(counts.task()));
}

}  // namespace

grid::TaskMap buildTaskMap(const TaskMapOptions& given, const ProgressFn& progress) {
  GDALAllRegister();
  const TaskMapOptions options = withIndexDefaults(given);
  const bool ccc_index = options.index == ChlorophyllIndex::CCC;
  auto report = [&](double fraction, const std::string& stage) {
    if (progress && !progress(fraction, stage)) throw InputError("cancelled by the user");
  };

  // Cheap checks first, before any file is opened.
  checkPlainOptions(options);
  const NamedBands wanted = wantedBands(options);
  std::vector<RasterSource> rasters;
  if (!ccc_index) rasters = openRasters(wanted);
  report(0.02, "open");

  // The area in WGS84 chooses the CRS. CCC is computed on the bands' own grid, inside the AOI,
  // and then stands for the input raster.
  const OGRSpatialReference wgs84 = detail::wgs84LonLat();
  const std::unique_ptr<OGRGeometry> aoi_wgs84 = readAoiWgs84(options, wgs84);
  CccRaster ccc;  // owns the pixels under the CCC raster's dataset
  if (ccc_index) {
    ccc = computeCccRaster(options, aoi_wgs84.get(), [&](double done) {
      return !progress || progress(0.02 + 0.03 * done, "ccc");
    });
    rasters.push_back(cccAsRaster(ccc, wanted.front().second.path, aoi_wgs84 != nullptr));
  }
  const OGREnvelope area_envelope = areaEnvelopeWgs84(rasters, aoi_wgs84.get(), wgs84);
  TargetGrid grid = metricGridCrs(options, area_envelope);
  refuseDistortedGrid(grid, area_envelope);
  std::vector<std::string> warnings;
  if (auto warning = distantZoneWarning(grid, area_envelope)) warnings.push_back(*warning);
  if (ccc_index) {
    for (const auto& [option, source] : ccc.sources) {
      const std::string evidence = levelOneCEvidence(source.path);
      if (evidence.empty()) continue;
      warnings.push_back("--index ccc: " + source.path +
                         " looks like Level-1C (top-of-atmosphere) data (" + evidence +
                         "); SL2P is made for L2A surface reflectance, so its CCC is biased: "
                         "use the scene's L2A product (sen2cor)");
      break;
    }
  }

  const TransformPtr wgs84_to_grid = makeTransform(wgs84, grid.srs);
  const AreaInGrid area = areaInGrid(options, rasters, aoi_wgs84.get(), wgs84_to_grid.get(), grid);
  const std::vector<Place> places = readPlaces(options, grid.srs, wgs84_to_grid.get());
  snapToCells(grid, extentHoldingPlaces(area.extent, places));

  const Thresholds fixed_thresholds = fixedThresholds(options);
  CellValues cells = warpOntoGrid(options, rasters, grid, fixed_thresholds, progress);
  report(0.86, "classify");
  Levels levels = classifyCells(options, std::move(cells), fixed_thresholds, area.aoi.get(), grid,
                                places, rasters.front().what);
  if (!levels.quantile_warning.empty()) warnings.push_back(levels.quantile_warning);
  if (!levels.canopy_warning.empty()) warnings.push_back(levels.canopy_warning);
  if (!levels.unimaged_warning.empty()) warnings.push_back(levels.unimaged_warning);
  report(0.9, "obstacles");

  grid::TaskMap map = emptyTaskMap(grid, options.levels);
  // The levels' buffer becomes the final codes, settled before any goes into the map.
  std::vector<std::uint8_t>& code = levels.code;
  burnObstacles(code, options, grid, warnings);
  const PlacedCells placed =
      placeStationsAndStart(map, code, places, options, grid, wgs84_to_grid.get());
  warnings.insert(warnings.end(), placed.merged.begin(), placed.merged.end());
  fillTaskMap(map, code, placed, grid, options.levels);
  if (map.taskCellCount() == 0) {
    if (levels.merged_patches > 0) {
      throw InputError("--min-patch-cells " + std::to_string(options.min_patch_cells) +
                       ": every priority patch is smaller, so no task cell is left; give a "
                       "smaller size");
    }
    throw InputError(rasters.front().what + ": no cell is a task cell under thresholds " +
                     joinNumbers(levels.thresholds.values) + "; lower the thresholds or --floor");
  }

  recordSources(map.metadata(), options, wanted, ccc.metadata, rasters.front());
  recordChoices(map.metadata(), options, grid, levels.thresholds, warnings, levels.merged_patches,
                area.aoi.get(), placed.start.source);
  recordCounts(map, options.levels);
  std::vector<grid::PointXY> pads;
  for (const Place& place : places) pads.push_back(place.xy);
  if (!pads.empty()) map.metadata()[kPadsMetadataKey] = padsMetadataValue(pads);
  report(1.0, "done");
  return map;
}

}  // namespace hcpp::geo
