#include "geo/taskmap_builder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geo/ccc_raster.h"
#include "geo/export_legs.h"  // kBoundaryMetadataKey
#include "geo/gdal_support.h"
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
  std::string what;              // how the message names it
  std::optional<LonLat> given;   // the coordinates as typed, for the LAT,LON hint
  bool station = true;           // false: the start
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

}  // namespace

grid::TaskMap buildTaskMap(const TaskMapOptions& given, const ProgressFn& progress) {
  GDALAllRegister();
  // CCC from the network is in ug/cm^2, not the paper's unknown unit: its levels come from
  // quantiles (the paper's own method, section 5) unless thresholds are given.
  const bool ccc_index = given.index == ChlorophyllIndex::CCC;
  TaskMapOptions options = given;
  if (ccc_index && options.thresholds.empty()) options.quantiles = true;
  // A single value per pixel to warp and classify: a CCC product, or CCC computed per pixel.
  const bool single_value = options.index == ChlorophyllIndex::None || ccc_index;
  auto report = [&](double fraction, const std::string& stage) {
    if (progress && !progress(fraction, stage)) throw InputError("cancelled by the user");
  };

  // -- Plain option checks first: they are cheap and need no file.
  checkPlainOptions(options);

  // -- Open the rasters.
  std::vector<std::pair<std::string, BandSource>> wanted;  // option name, source
  if (ccc_index) {
    // Opened, checked and evaluated at the bands' own resolution below, once the AOI is known.
    wanted = cccBandSources(options);
  } else if (options.index == ChlorophyllIndex::None) {
    if (options.input.empty()) throw InputError("INPUT: give the CCC raster to classify");
    wanted.push_back({"INPUT", {options.input, options.band}});
  } else {
    std::vector<std::pair<std::string, const BandSource*>> needed;
    switch (options.index) {
      case ChlorophyllIndex::CIRedEdge:
      case ChlorophyllIndex::NDRE:
        needed = {{"--b5", &options.b5}, {"--b8a", &options.b8a}};
        break;
      case ChlorophyllIndex::NDVI:
        needed = {{"--b4", &options.b4}, {"--b8", &options.b8}};
        break;
      case ChlorophyllIndex::MTCI:
        needed = {{"--b4", &options.b4}, {"--b5", &options.b5}, {"--b6", &options.b6}};
        break;
      case ChlorophyllIndex::None:
      case ChlorophyllIndex::CCC:
        break;
    }
    for (const auto& [name, source] : needed) {
      if (source->empty()) {
        std::string list;
        for (const auto& n : needed) list += (list.empty() ? "" : " ") + n.first;
        throw InputError(std::string("--index ") + indexName(options.index) + " needs " + list +
                         "; " + name + " is missing (a file, or FILE:BAND of a stack)");
      }
      wanted.push_back({name, *source});
    }
  }
  std::vector<RasterSource> rasters;
  for (const auto& [name, source] : wanted) {
    if (ccc_index) break;
    const bool is_input = name == "INPUT";
    rasters.push_back(openRaster(source.path, source.band,
                                 is_input ? source.path : name + " " + source.path,
                                 is_input ? "--band" : name + " FILE:"));
  }
  report(0.02, "open");

  // -- The area: the AOI or the raster footprint(s), in WGS84 to choose the CRS.
  const OGRSpatialReference wgs84 = detail::wgs84LonLat();
  std::unique_ptr<OGRGeometry> aoi_wgs84;
  if (!options.aoi.empty()) {
    Geometries geometries = readGeometries(options.aoi, options.aoi, wgs84);
    aoi_wgs84 = polygonUnion(geometries);
    if (!aoi_wgs84) {
      throw InputError(options.aoi +
                       ": the field boundary has no polygons; give a polygon "
                       "layer (points and lines cannot bound a field)");
    }
  }
  // -- CCC per pixel, on the bands' own grid; it then stands for the input raster.
  CccRaster ccc;
  if (ccc_index) {
    ccc = computeCccRaster(options, aoi_wgs84.get(), [&](double done) {
      return !progress || progress(0.02 + 0.03 * done, "ccc");
    });
    RasterSource source;
    source.what = "--index ccc";
    source.path = wanted.front().second.path;
    source.ds = std::move(ccc.ds);
    const OGRSpatialReference* srs = source.ds->GetSpatialRef();
    source.srs = *srs;
    source.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    source.ds->GetGeoTransform(source.transform);
    source.width = source.ds->GetRasterXSize();
    source.height = source.ds->GetRasterYSize();
    if (!ccc.metadata.count("ccc_min")) {  // no pixel with a value
      throw InputError("--index ccc: no pixel" + std::string(aoi_wgs84 ? " in the AOI" : "") +
                       " has a valid CCC (" + ccc.metadata["ccc_invalid_pixels"] +
                       " invalid: outside the network's definition domain, clouds or no "
                       "data); check the bands, their scaling (--scale/--offset) and the angles");
    }
    rasters.push_back(std::move(source));
  }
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

  // -- The target CRS.
  TargetGrid grid;
  grid.cell = options.cell_size;
  if (options.crs == "auto") {
    const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
    const double lat = (area_envelope.MinY + area_envelope.MaxY) / 2;
    grid.definition = "EPSG:" + std::to_string(utmEpsgFor(lon, lat));
  } else {
    grid.definition = options.crs;
  }
  grid.wkt = grid::crsToWkt(grid.definition, "--crs");
  grid.srs.importFromWkt(grid.wkt.c_str());
  grid.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (!grid.srs.IsProjected() || std::abs(grid.srs.GetLinearUnits() - 1.0) > 1e-9) {
    throw InputError("--crs " + grid.definition +
                     ": the task map needs a projected CRS in metres (a UTM zone); use auto");
  }
  // A UTM zone far from the area distorts distances and areas (a 125 E field in zone 1 comes out
  // at twice its width): accepted, since it may be the farm's convention, but said.
  std::vector<std::string> warnings;
  {
    int north = 0;
    const int zone = grid.srs.GetUTMZone(&north);
    const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
    const int area_zone = utmEpsgFor(lon, 0.0) - 32600;
    const int apart = std::min(std::abs(zone - area_zone), 60 - std::abs(zone - area_zone));
    if (zone != 0 && apart > 2) {
      warnings.push_back("--crs " + grid.definition + " is UTM zone " + std::to_string(zone) +
                         ", " + std::to_string(apart) + " zones from the area's zone " +
                         std::to_string(area_zone) +
                         "; distances and areas will be distorted (use --crs auto)");
    }
  }

  // -- The grid's extent, snapped to the cell size.
  TransformPtr wgs84_to_grid = makeTransform(wgs84, grid.srs);
  std::unique_ptr<OGRGeometry> aoi;
  if (aoi_wgs84) aoi = transformed(*aoi_wgs84, wgs84_to_grid.get(), options.aoi);
  std::unique_ptr<OGRGeometry> raster_area;
  for (const RasterSource& r : rasters) {
    TransformPtr to_grid = makeTransform(r.srs, grid.srs);
    auto outline = transformed(*footprint(r), to_grid.get(), r.what);
    raster_area = raster_area
                      ? std::unique_ptr<OGRGeometry>(raster_area->Intersection(outline.get()))
                      : std::move(outline);
  }
  if (aoi && !aoi->Intersects(raster_area.get())) {
    throw InputError(options.aoi + ": the field boundary does not overlap the raster " +
                     rasters.front().what + "; check that they cover the same place");
  }
  OGREnvelope extent;
  (aoi ? aoi.get() : raster_area.get())->getEnvelope(&extent);
  const double width_m = extent.MaxX - extent.MinX;
  const double height_m = extent.MaxY - extent.MinY;
  if (grid.cell > width_m || grid.cell > height_m) {
    throw InputError("--cell-size " + number(grid.cell) + ": larger than the area (" +
                     number(std::round(width_m)) + " m x " + number(std::round(height_m)) +
                     " m); choose a smaller cell size");
  }

  // -- Stations and start, in the grid's CRS. One a little outside the area (a farm track beside
  // the field, a yard across the road) grows the grid to hold it, with non-task cells between;
  // farther away it is refused below, as a likely mistake (a swapped LAT,LON, another field).
  std::vector<Place> places;
  for (const std::string& path : options.station_files) {
    int points = 0;
    for (const auto& g : readGeometries(path, path, grid.srs)) {
      std::vector<const OGRPoint*> found;
      if (wkbFlatten(g->getGeometryType()) == wkbPoint) {
        found.push_back(g->toPoint());
      } else if (wkbFlatten(g->getGeometryType()) == wkbMultiPoint) {
        for (const OGRGeometry* part : *g->toMultiPoint()) found.push_back(part->toPoint());
      }
      for (const OGRPoint* point : found) {
        ++points;
        places.push_back({{point->getX(), point->getY()},
                          path + ": station " + std::to_string(points), std::nullopt, true});
      }
    }
    if (points == 0) {
      throw InputError(path + ": no points in the charging-station file; give a point layer");
    }
  }
  auto projected = [&](LonLat p) {
    double x = p.lon, y = p.lat;
    if (!wgs84_to_grid->Transform(1, &x, &y)) return grid::PointXY{NAN, NAN};
    return grid::PointXY{x, y};
  };
  for (LonLat p : options.stations) {
    places.push_back({projected(p), "--station " + lonLatText(p), p, true});
  }
  if (options.start) {
    places.push_back(
        {projected(*options.start), "--start " + lonLatText(*options.start), *options.start, false});
  }
  const OGREnvelope area_extent = extent;
  for (const Place& place : places) {
    if (distanceOutside(area_extent, place.xy) <= kMaxPlaceDistanceM) {
      extent.Merge(place.xy.x, place.xy.y);
    }
  }

  // Snapped outwards to whole cells. The tolerance keeps an edge that lies on a cell multiple
  // (an AOI drawn on the grid) from gaining an empty row through rounding in the reprojection.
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

  // -- Thresholds, when the data does not decide them: then a single band can be classified
  // chunk by chunk as the warper writes it, and no whole-grid float raster is ever kept.
  Thresholds thresholds;
  if (options.quantiles) {
    // Computed from the values below.
  } else if (!options.thresholds.empty()) {
    thresholds.values = options.thresholds;
    thresholds.method = "given (--thresholds)";
  } else {
    thresholds.values = paperThresholds();
    thresholds.method = "paper CCC thresholds (Fu et al. 2025, section 2.1)";
  }
  // Each cell's level (0 for non-task) by its value alone, or kNoValue where the value is NaN
  // (no valid pixel, or an index that is undefined there); the valid share and the AOI are
  // applied afterwards.
  constexpr std::uint8_t kNoValue = 0xff;
  auto levelOfValue = [&](float v) {
    return std::isfinite(v)
               ? static_cast<std::uint8_t>(classify(v, thresholds.values, options.invert))
               : kNoValue;
  };

  // -- Warp every band onto the grid and compute the value to classify.
  const std::size_t cells = static_cast<std::size_t>(grid.rows) * grid.cols;
  std::vector<std::uint8_t> level_of;
  std::vector<std::uint8_t> valid_percent;
  std::vector<float> value;
  if (single_value && !options.quantiles) {
    // Chunks the warper skips (no source pixel in them) are never written: they stay kNoValue.
    level_of.assign(cells, kNoValue);
    const ChunkFn classify_chunk = [&](int x, int y, int w, int h, const float* values) {
      for (int r = 0; r < h; ++r) {
        std::uint8_t* out = level_of.data() + static_cast<std::size_t>(y + r) * grid.cols + x;
        const float* in = values + static_cast<std::size_t>(r) * w;
        for (int c = 0; c < w; ++c) out[c] = levelOfValue(in[c]);
      }
    };
    const RasterSource& r = rasters.front();
    // Computed CCC is already physical, with NaN for invalid pixels: --scale, --offset and
    // --nodata were the bands'.
    valid_percent =
        warpBand(r,
                 ccc_index ? ValueScaling{}
                           : withOverrides(taggedScaling(r.ds->GetRasterBand(r.band)), options),
                 ccc_index ? std::nullopt : options.nodata, grid, options.resampling, progress,
                 0.05, 0.85, classify_chunk)
            .valid_percent;
  } else {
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
    if (single_value) {
      value = std::move(warped[0].value);
      valid_percent = std::move(warped[0].valid_percent);
    } else {
      value.assign(cells, kNaN);
      valid_percent.assign(cells, 0);
      for (std::size_t c = 0; c < cells; ++c) {
        std::uint8_t share = 255;
        for (const WarpedBand& w : warped) share = std::min(share, w.valid_percent[c]);
        valid_percent[c] = share;
        auto band = [&](std::size_t k) { return static_cast<double>(warped[k].value[c]); };
        double v = NAN;
        // Band order is that of `needed` above.
        switch (options.index) {
          case ChlorophyllIndex::CIRedEdge:
            v = band(1) / band(0) - 1.0;
            break;
          case ChlorophyllIndex::NDRE:
            v = (band(1) - band(0)) / (band(1) + band(0));
            break;
          case ChlorophyllIndex::NDVI:
            v = (band(1) - band(0)) / (band(1) + band(0));
            break;
          case ChlorophyllIndex::MTCI:
            v = (band(2) - band(1)) / (band(1) - band(0));
            break;
          case ChlorophyllIndex::None:
          case ChlorophyllIndex::CCC:
            break;
        }
        value[c] = std::isfinite(v) ? static_cast<float>(v) : kNaN;
      }
    }
  }
  report(0.86, "classify");

  // -- Which cells may be classified: enough valid pixels, and inside the AOI.
  std::vector<std::uint8_t> inside;
  if (aoi) {
    // Cell centres decide, not all-touched: a cell mostly outside the boundary is not sprayed.
    inside = rasterize({aoi.get()}, grid, false, options.aoi);
  }
  const double min_percent = options.min_valid * 100.0 - 1e-9;
  auto usable = [&](std::size_t c) {
    return std::isfinite(value[c]) && valid_percent[c] >= min_percent && (!aoi || inside[c]);
  };

  // -- Thresholds from the data. The cells cropped away below are all NaN or outside the AOI,
  // so they would not count here either.
  std::string quantile_warning;
  if (options.quantiles) {
    // No --floor means no floor: every valid cell is a task cell. The paper's CCC floor would
    // be in another unit than an index or a rescaled band, and naming a floor the user never
    // gave in an error helps nobody.
    const double floor = options.floor                 ? *options.floor
                         : !options.thresholds.empty() ? options.thresholds.front()
                                                       : -kInf;
    const double cap = options.thresholds.empty() ? kInf : options.thresholds.back();
    std::vector<float> above;
    for (std::size_t c = 0; c < cells; ++c) {
      if (usable(c) && value[c] >= floor && value[c] <= cap) above.push_back(value[c]);
    }
    if (above.empty()) {
      throw InputError(std::isfinite(floor) ? "--floor " + number(floor) +
                                                  ": no cell reaches the non-task floor; lower "
                                                  "--floor or check the input"
                                            : rasters.front().what +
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
    // not crop: say so rather than plan priorities on them.
    const auto [lowest, highest] = std::minmax_element(above.begin(), above.end());
    const double spread = static_cast<double>(*highest) - *lowest;
    for (std::size_t i = 1; i + 2 < thresholds.values.size(); ++i) {
      const double gap = thresholds.values[i + 1] - thresholds.values[i];
      if (spread > 0 && gap < 0.02 * spread) {
        quantile_warning = "levels " + std::to_string(i) + " and " + std::to_string(i + 1) +
                           " are split by only " + number(gap) + " (" +
                           number(100.0 * gap / spread) +
                           " % of the value range): the classes may be noise; use fewer "
                           "--levels or fixed --thresholds";
        break;
      }
    }
  }
  if (level_of.empty()) {
    level_of.resize(cells);
    for (std::size_t c = 0; c < cells; ++c) level_of[c] = levelOfValue(value[c]);
    value = {};
  }

  // Without an AOI the extent is that of the valid data: trim empty rows and columns.
  int top = grid.rows, bottom = -1, left = grid.cols, right = -1;
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = level_of.data() + static_cast<std::size_t>(r) * grid.cols;
    const std::uint8_t* row_inside =
        aoi ? inside.data() + static_cast<std::size_t>(r) * grid.cols : nullptr;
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
    throw InputError(rasters.front().what +
                     ": every pixel in the area is nodata (nodata value, "
                     "NaN or inf); check --band, --nodata and --aoi");
  }
  // The trim keeps the stations and the start that grew the grid.
  for (const Place& place : places) {
    const double col = std::floor((place.xy.x - grid.min_x) / grid.cell);
    const double row = std::floor((grid.max_y - place.xy.y) / grid.cell);
    if (!(row >= 0 && row < grid.rows && col >= 0 && col < grid.cols)) continue;
    top = std::min(top, int(row)), bottom = std::max(bottom, int(row));
    left = std::min(left, int(col)), right = std::max(right, int(col));
  }

  // -- Classify: a level only where the share of valid pixels is enough, inside the AOI.
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint8_t level = level_of[c];
    level_of[c] = level != kNoValue && valid_percent[c] >= min_percent && (!aoi || inside[c])
                      ? level
                      : std::uint8_t{0};
  }
  valid_percent = {};
  inside = {};
  if (!aoi && (top > 0 || left > 0 || bottom < grid.rows - 1 || right < grid.cols - 1)) {
    const int rows = bottom - top + 1, cols = right - left + 1;
    // In place: every row moves to an earlier (or the same) position.
    for (int r = 0; r < rows; ++r) {
      std::memmove(level_of.data() + static_cast<std::size_t>(r) * cols,
                   level_of.data() + static_cast<std::size_t>(r + top) * grid.cols + left, cols);
    }
    level_of.resize(static_cast<std::size_t>(rows) * cols);
    level_of.shrink_to_fit();
    grid.min_x += left * grid.cell;
    grid.max_y -= top * grid.cell;
    grid.rows = rows;
    grid.cols = cols;
  }
  const std::size_t grid_cells = static_cast<std::size_t>(grid.rows) * grid.cols;
  int merged_patches = 0;
  if (options.min_patch_cells > 1) {
    merged_patches =
        mergeSmallPatches(level_of, grid.rows, grid.cols, options.levels, options.min_patch_cells);
  }
  report(0.9, "obstacles");

  grid::TaskMap map(grid.rows, grid.cols, options.levels);
  map.geo().crs_wkt = grid.wkt;
  map.geo().crs_definition = grid.definition;
  map.geo().origin_x = grid.min_x;
  map.geo().origin_y = grid.max_y;
  map.geo().cell_size = grid.cell;
  // Final codes are settled here first (in the levels' buffer), and copied into the map only
  // once the start and the stations are known (the map refuses a task cell under its start).
  std::vector<std::uint8_t>& code = level_of;

  // -- Obstacles.
  for (const std::string& path : options.obstacles) {
    Geometries geometries = readGeometries(path, path, grid.srs);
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
    for (std::size_t c = 0; c < grid_cells; ++c) {
      if (mask[c]) code[c] = grid::TaskMap::kObstacleCode;
    }
  }

  // -- Stations and start. They take their cell out of the task area.
  auto placeLonLat = [&](LonLat p) { return map.geo().cellAt(projected(p)); };
  auto checkPlace = [&](grid::Cell cell, const std::string& what, const std::string& hint = "") {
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
  };
  // A point given as LAT,LON lands far away; when the swapped pair falls on the grid, say so.
  auto lonLatHint = [&](const std::optional<LonLat>& given) {
    if (!given || !(std::abs(given->lon) <= 90.0)) return std::string();
    const LonLat p = *given;
    return map.inBounds(placeLonLat({p.lat, p.lon}))
               ? std::string("; swapped, ") + lonLatText({p.lat, p.lon}) +
                     " is on the grid: give LONGITUDE,LATITUDE"
               : std::string();
  };
  std::vector<std::pair<grid::Cell, std::string>> stations;
  std::vector<std::string> hints;  // per station: the LAT,LON hint of a --station
  for (const Place& place : places) {
    if (!place.station) continue;
    stations.push_back({map.geo().cellAt(place.xy), place.what});
    hints.push_back(lonLatHint(place.given));
  }
  std::vector<grid::Cell> station_cells;
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const auto& [cell, what] = stations[i];
    checkPlace(cell, what, hints[i]);
    // Two stations in one cell count once.
    if (std::find(station_cells.begin(), station_cells.end(), cell) == station_cells.end()) {
      station_cells.push_back(cell);
    }
  }
  std::string start_source;
  std::optional<grid::Cell> start;
  if (options.start) {
    const std::string what = "--start " + lonLatText(*options.start);
    start = placeLonLat(*options.start);
    checkPlace(*start, what, lonLatHint(options.start));
    start_source = what;
  } else if (!station_cells.empty()) {
    start = station_cells.front();
    start_source = "first charging station";
  } else {
    // No station and no start: the home base is the free (non-task, non-obstacle) cell nearest
    // the centre of the task cells (a track or a gap in the crop), so that every sortie starts
    // close to its work and a full battery reaches the whole field from it; in a grid of task
    // cells only, the grid-edge cell nearest that centre, taken out of the task area (as --start
    // would). Ties go to the first cell in row order.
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
    auto nearest = [&](auto&& eligible) {
      std::optional<grid::Cell> best;
      double best_d2 = 0;
      for (std::size_t c = 0; c < grid_cells; ++c) {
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
    };
    auto on_edge = [&](grid::Cell cell) {
      return cell.row == 0 || cell.col == 0 || cell.row == grid.rows - 1 ||
             cell.col == grid.cols - 1;
    };
    start = nearest([&](std::size_t c, grid::Cell) { return code[c] == 0; });
    start_source = "home base: the free cell nearest the field's centre (no --start or station)";
    if (!start) {
      start = nearest([&](std::size_t c, grid::Cell cell) {
        return on_edge(cell) && code[c] != grid::TaskMap::kObstacleCode;
      });
      start_source =
          "home base: the grid-edge cell nearest the field's centre, taken out of the task (no "
          "--start or station, and no free cell)";
    }
    if (!start) {
      throw InputError("--obstacles: every cell is an obstacle; there is nothing to plan");
    }
    code[map.index(*start)] = 0;
  }
  map.setStart(*start);
  for (grid::Cell s : station_cells) map.addStation(s);
  std::vector<grid::CellClass> classes(options.levels + 1);
  for (int k = 1; k <= options.levels; ++k) classes[k] = grid::CellClass::priority(k);
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = code.data() + static_cast<std::size_t>(r) * grid.cols;
    for (int c = 0; c < grid.cols; ++c) {
      if (row[c] == 0) continue;
      map.set({r, c}, row[c] == grid::TaskMap::kObstacleCode ? grid::CellClass::obstacle()
                                                             : classes[row[c]]);
    }
  }
  if (map.taskCellCount() == 0) {
    throw InputError(rasters.front().what + ": no cell is a task cell under thresholds " +
                     joinNumbers(thresholds.values) + "; lower the thresholds or --floor");
  }

  // -- Provenance: everything a later reader needs to trust or redo the map.
  auto& meta = map.metadata();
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
    meta["value"] = ccc_index
                        ? "CCC in ug/cm^2 from L2A reflectance by the SL2P LAI_Cab network (S2 "
                          "Toolbox biophysical processor), per band pixel before resampling"
                        : std::string(indexName(options.index)) +
                              " from reflectance (integers divided by 10000 unless a scale tag "
                              "is set)";
    for (const auto& [key, text] : ccc.metadata) meta[key] = text;
  }
  meta["source_size_px"] =
      std::to_string(rasters.front().width) + "x" + std::to_string(rasters.front().height);
  if (options.nodata) meta["nodata_override"] = number(*options.nodata);
  if (options.scale) meta["scale_override"] = number(*options.scale);
  if (options.offset) meta["offset_override"] = number(*options.offset);
  meta["crs"] = grid.definition + (options.crs == "auto" ? " (auto: UTM zone of the area)" : "");
  meta["cell_size_m"] = number(grid.cell);
  meta["resampling"] = options.resampling == Resampling::Average    ? "average"
                       : options.resampling == Resampling::Bilinear ? "bilinear"
                                                                    : "nearest";
  meta["levels"] = std::to_string(options.levels);
  meta["thresholds"] = joinNumbers(thresholds.values);
  meta["threshold_method"] = thresholds.method;
  if (!quantile_warning.empty()) warnings.push_back(quantile_warning);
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
  meta["start_source"] = start_source;
  const grid::ClassCounts counts = map.counts();
  for (int k = 1; k <= options.levels; ++k) {
    meta["cells_level_" + std::to_string(k)] = std::to_string(counts.per_level[k - 1]);
    meta["hectares_level_" + std::to_string(k)] = number(map.hectares(counts.per_level[k - 1]));
  }
  meta["cells_non_task"] = std::to_string(counts.non_task);
  meta["cells_obstacle"] = std::to_string(counts.obstacle);
  meta["hectares_task"] = number(map.hectares(counts.task()));
  report(1.0, "done");
  return map;
}

}  // namespace hcpp::geo
