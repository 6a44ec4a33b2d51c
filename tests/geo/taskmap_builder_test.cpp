// geo::buildTaskMap on synthetic rasters whose every pixel the test chooses.
#include <gdal.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>
#include <ogr_geometry.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "geo/taskmap_builder.h"
#include "geo_test_util.h"
#include "grid/errors.h"
#include "grid/geo_ref.h"

namespace hcpp::testing {
namespace {

using geo::TaskMapOptions;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class TaskMapBuilder : public GeoTempDir {
 protected:
  // A UTM 51N raster of 20 m pixels aligned to the 20 m grid, so each pixel is one cell.
  std::string utmRaster(const std::vector<double>& values, int cols, int rows,
                        const std::string& name = "ccc.tif") {
    RasterSpec spec;
    spec.cols = cols;
    spec.rows = rows;
    writeRaster(path(name), spec, values);
    return path(name);
  }
  TaskMapOptions options(const std::string& input) {
    TaskMapOptions o;
    o.input = input;
    o.crs = "EPSG:32651";
    return o;
  }
};

int levelAt(const grid::TaskMap& map, int row, int col) {
  return map.level({row, col});
}

TEST_F(TaskMapBuilder, KnownValuesGiveExactClassCounts) {
  std::vector<double> values;
  for (int r = 0; r < 10; ++r) {
    const double v = r < 2 ? 50000 : r < 5 ? 150000 : r < 8 ? 300000 : 500000;
    for (int c = 0; c < 10; ++c) values.push_back(v);
  }
  const grid::TaskMap map = geo::buildTaskMap(options(utmRaster(values, 10, 10)));
  ASSERT_EQ(map.rows(), 10);
  ASSERT_EQ(map.cols(), 10);
  EXPECT_EQ(map.geo().origin_x, 500000);
  EXPECT_EQ(map.geo().origin_y, 4800000);
  const grid::ClassCounts counts = map.counts();
  EXPECT_EQ(counts.non_task, 20);
  EXPECT_EQ(counts.per_level, (std::vector<int>{20, 30, 30}));
  EXPECT_EQ(counts.obstacle, 0);
  EXPECT_EQ(map.metadata().at("thresholds"), "100000,230000,410000,inf");
}

TEST_F(TaskMapBuilder, PaperThresholdsHitTheRightLevelsAtTheirBoundaries) {
  // A value on a boundary belongs to the level above it; below 100000 is non-task.
  const std::vector<double> values = {99999, 100000, 229999, 230000, 409999, 410000, 410001, 9e6};
  const std::vector<int> expected = {0, 3, 3, 2, 2, 1, 1, 1};
  std::vector<double> raster;
  for (int r = 0; r < 2; ++r) raster.insert(raster.end(), values.begin(), values.end());
  const grid::TaskMap map = geo::buildTaskMap(options(utmRaster(raster, 8, 2)));
  ASSERT_EQ(map.cols(), 8);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(levelAt(map, 1, c), expected[c]) << values[c];
}

TEST_F(TaskMapBuilder, ExplicitThresholdsCapAndInvert) {
  const std::vector<double> raster = {5, 15, 25, 35, 45, 5, 15, 25, 35, 45};
  TaskMapOptions o = options(utmRaster(raster, 5, 2));
  o.thresholds = {10, 20, 30, 40};  // 3 levels, cap 40: 45 is implausible and left non-task
  grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(levelAt(map, 1, 0), 0);
  EXPECT_EQ(levelAt(map, 1, 1), 3);
  EXPECT_EQ(levelAt(map, 1, 2), 2);
  EXPECT_EQ(levelAt(map, 1, 3), 1);
  EXPECT_EQ(levelAt(map, 1, 4), 0);
  o.invert = true;
  map = geo::buildTaskMap(o);
  EXPECT_EQ(levelAt(map, 1, 1), 1);
  EXPECT_EQ(levelAt(map, 1, 3), 3);
}

// NDVI stored as integers x250 with a scale tag: thresholds are given in NDVI, as the tag says.
TEST_F(TaskMapBuilder, ThresholdsAreInThePhysicalUnitsOfTheScaleTag) {
  std::vector<double> stored;
  for (int i = 0; i < 120; ++i) stored.push_back(i < 40 ? 25 : i < 80 ? 150 : 225);  // 0.1 0.6 0.9
  const std::string input = utmRaster(stored, 12, 10);
  {
    GDALDatasetH ds = GDALOpen(input.c_str(), GA_Update);
    ASSERT_NE(ds, nullptr);
    GDALSetRasterScale(GDALGetRasterBand(ds, 1), 0.004);
    GDALClose(ds);
  }
  TaskMapOptions o = options(input);
  o.levels = 2;
  o.thresholds = {0.2, 0.75, std::numeric_limits<double>::infinity()};
  const grid::TaskMap map = geo::buildTaskMap(o);
  // 0.1 is below the floor; 0.9 is level 1 (highest first), 0.6 level 2.
  EXPECT_EQ(map.counts().per_level, (std::vector<int>{40, 40}));
}

TEST_F(TaskMapBuilder, QuantilesWithoutAFloorMakeEveryValidCellATaskCell) {
  std::vector<double> raster;
  for (int i = 0; i < 120; ++i) raster.push_back(i < 20 ? 1.0 : 10.0 + i);  // CCC far below 1e5
  TaskMapOptions o = options(utmRaster(raster, 12, 10));
  o.quantiles = true;
  const grid::TaskMap map = geo::buildTaskMap(o);
  // Every cell but the home base (taken out of a grid with no free cell) is a task cell.
  EXPECT_EQ(map.taskCellCount(), 119);
  EXPECT_NE(map.metadata().at("threshold_method").find("no --floor"), std::string::npos);
  EXPECT_EQ(map.metadata().count("warning"), 0u);
}

TEST_F(TaskMapBuilder, QuantileClassesThatAreNoiseAreWarnedAbout) {
  std::vector<double> raster;
  // Two thirds of the cells share one value: both quantile boundaries fall on it.
  for (int i = 0; i < 120; ++i) raster.push_back(i >= 20 && i < 100 ? 50.0 : 1.0 + i);
  TaskMapOptions o = options(utmRaster(raster, 12, 10));
  o.quantiles = true;
  o.levels = 3;
  const grid::TaskMap map = geo::buildTaskMap(o);
  ASSERT_EQ(map.metadata().count("warning"), 1u);
  EXPECT_NE(map.metadata().at("warning").find("may be noise"), std::string::npos);

  // Four levels, half the cells on one value: the second-lowest bin is empty, which is level 3
  // (highest values are level 1), or level 2 with --invert.
  raster.clear();
  for (int i = 0; i < 120; ++i) raster.push_back(i < 30 ? 1.0 + i : i < 90 ? 50.0 : 100.0 + i);
  TaskMapOptions four = options(utmRaster(raster, 12, 10));
  four.quantiles = true;
  four.levels = 4;
  const std::string warning = geo::buildTaskMap(four).metadata().at("warning");
  EXPECT_NE(warning.find("level 3 spans only"), std::string::npos) << warning;
  // The two bounds are printed with the digits that tell them apart.
  EXPECT_EQ(warning.find("from 50 to 50)"), std::string::npos) << warning;
  four.invert = true;
  const std::string inverted = geo::buildTaskMap(four).metadata().at("warning");
  EXPECT_NE(inverted.find("level 2 spans only"), std::string::npos) << inverted;
}

// A ratio index (MTCI) has a few huge values where its denominator is near zero: they must not
// make evenly spread classes look narrow.
TEST_F(TaskMapBuilder, AFewOutliersDoNotMakeWideClassesLookLikeNoise) {
  std::vector<double> raster;
  for (int i = 0; i < 120; ++i) raster.push_back(i < 2 ? 1e6 : 1.0 + i);
  TaskMapOptions o = options(utmRaster(raster, 12, 10));
  o.quantiles = true;
  o.levels = 3;
  const grid::TaskMap map = geo::buildTaskMap(o);
  const auto warning = map.metadata().find("warning");
  EXPECT_TRUE(warning == map.metadata().end()) << warning->second;
}

TEST_F(TaskMapBuilder, QuantilesGiveEqualCountsAboveTheFloor) {
  std::vector<double> raster;
  for (int i = 0; i < 120; ++i) raster.push_back(i < 20 ? 1.0 : 10.0 + i);  // 20 below the floor
  TaskMapOptions o = options(utmRaster(raster, 12, 10));
  o.quantiles = true;
  o.floor = 5.0;
  o.levels = 4;
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.counts().per_level, (std::vector<int>{25, 25, 25, 25}));
  EXPECT_EQ(map.counts().non_task, 20);
  // The highest values are level 1.
  EXPECT_EQ(levelAt(map, 9, 11), 1);
  EXPECT_EQ(levelAt(map, 2, 0), 4);
  EXPECT_NE(map.metadata().at("threshold_method").find("quantiles of 100 cells"),
            std::string::npos);
}

// Equal counts of the cells that are sprayed: cells an obstacle takes (a lake, whose water ranks
// lowest) do not count in the quantiles.
TEST_F(TaskMapBuilder, QuantilesRankOnlyTheCellsObstaclesLeave) {
  std::vector<double> raster;
  for (int i = 0; i < 120; ++i) raster.push_back(1.0 + i);  // rising row by row
  TaskMapOptions o = options(utmRaster(raster, 12, 10));
  o.quantiles = true;
  o.levels = 4;
  // Rows 0 and 1 (the 24 lowest values), with the 3 m buffer still inside them.
  writeFile(path("lake.geojson"), geoJson({polygonJson(500005, 4799995, 500235, 4799965)}, 32651));
  o.obstacles = {path("lake.geojson")};
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.counts().obstacle, 24);
  // 24 a level (the home base takes one task cell, as no free cell is left for it); ranked over
  // all 120 the lowest level would keep 6.
  for (int count : map.counts().per_level) EXPECT_GE(count, 23);
  EXPECT_EQ(map.taskCellCount(), 95);
  EXPECT_NE(map.metadata().at("threshold_method").find("quantiles of 96 "), std::string::npos)
      << map.metadata().at("threshold_method");
}

TEST_F(TaskMapBuilder, FixedThresholdsClassifiedPerChunkMatchTheStoredValues) {
  // Fixed thresholds classify each chunk as the warper writes it; quantiles keep the warped
  // values and classify afterwards. The quantiles' own thresholds given back as --thresholds
  // must give the same map, nodata and the partial cells at the reprojected edges included.
  RasterSpec spec;
  spec.cols = 80;
  spec.rows = 70;
  spec.crs = "EPSG:4326";
  spec.has_nodata = true;
  spec.nodata = -1;
  const double transform[6] = {125.4, 0.00025, 0, 43.8, 0, -0.00018};
  std::copy(transform, transform + 6, spec.transform);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ccc(50000, 600000);
  std::vector<double> values(80 * 70);
  for (double& v : values) v = ccc(rng);
  for (int i = 0; i < 40; ++i) values[i * 97 % values.size()] = i % 2 ? -1 : kNaN;
  writeRaster(path("ccc.tif"), spec, values);
  TaskMapOptions o;
  o.input = path("ccc.tif");
  o.quantiles = true;
  const grid::TaskMap from_values = geo::buildTaskMap(o);
  o.quantiles = false;
  o.thresholds = geo::parseThresholds(from_values.metadata().at("thresholds"), "--thresholds");
  // The quantiles are Float32 values, printed with 10 digits: back to the exact float.
  for (double& t : o.thresholds) t = static_cast<float>(t);
  const grid::TaskMap per_chunk = geo::buildTaskMap(o);
  ASSERT_EQ(per_chunk.rows(), from_values.rows());
  ASSERT_EQ(per_chunk.cols(), from_values.cols());
  EXPECT_EQ(per_chunk.codes(), from_values.codes());
  EXPECT_GT(per_chunk.taskCellCount(), 1000);
}

TEST_F(TaskMapBuilder, NanInfinityAndNodataAreNeverTaskCells) {
  RasterSpec spec;
  spec.cols = 6;
  spec.rows = 2;
  spec.has_nodata = true;
  spec.nodata = -9999;
  writeRaster(path("ccc.tif"), spec,
              {kNaN, kInf, -kInf, -9999, 300000, 7, 300000, 300000, 300000, 300000, 300000, 7});
  TaskMapOptions o = options(path("ccc.tif"));
  grid::TaskMap map = geo::buildTaskMap(o);
  ASSERT_EQ(map.cols(), 6);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(levelAt(map, 0, c), 0) << c;
  EXPECT_EQ(levelAt(map, 0, 4), 2);
  // --nodata overrides the file's: 7 becomes nodata, -9999 becomes a (low) value.
  o.nodata = 7;
  map = geo::buildTaskMap(o);
  EXPECT_EQ(map.cols(), 5);  // the valid-data extent lost the last column
}

TEST_F(TaskMapBuilder, ValidShareAndMeanOfValidPixelsPerCell) {
  // 10 m pixels, 20 m cells: each cell averages a 2x2 block.
  RasterSpec spec;
  spec.cols = 4;
  spec.rows = 2;
  spec.transform[1] = 10;
  spec.transform[5] = -10;
  // Cell 0: one of four pixels invalid, the rest 300000 -> mean 300000 (II), share 0.75.
  // Cell 1: three of four invalid -> share 0.25.
  writeRaster(path("ccc.tif"), spec, {300000, kNaN, kNaN, kNaN, 300000, 300000, kNaN, 500000});
  TaskMapOptions o = options(path("ccc.tif"));
  grid::TaskMap map = geo::buildTaskMap(o);
  ASSERT_EQ(map.rows(), 1);
  ASSERT_EQ(map.cols(), 2);
  EXPECT_EQ(levelAt(map, 0, 0), 2);
  EXPECT_EQ(levelAt(map, 0, 1), 0);
  o.min_valid = 0.25;
  map = geo::buildTaskMap(o);
  EXPECT_EQ(levelAt(map, 0, 1), 1);  // the one valid pixel, 500000
  // At 0.8 the 0.75 cell drops out too, which leaves nothing to spray: an error, not a map.
  o.min_valid = 0.8;
  EXPECT_THROW(geo::buildTaskMap(o), InputError);
}

TEST_F(TaskMapBuilder, CoverageShareOfAnAllValidRasterMatchesTheWarpedMask) {
  // An all-valid raster takes the outline shortcut for the valid share; one nodata pixel forces
  // the warped validity mask. Away from that pixel the two must agree, edges included (within
  // one cell on the map's border, where a share near --min-valid may round either way).
  RasterSpec spec;
  spec.cols = 60;
  spec.rows = 50;
  spec.crs = "EPSG:4326";
  const double transform[6] = {125.4, 0.00025, 0, 43.8, 0, -0.00018};
  std::copy(transform, transform + 6, spec.transform);
  std::vector<double> values(60 * 50, 300000);
  values[25 * 60 + 30] = 12345;
  writeRaster(path("ccc.tif"), spec, values);
  TaskMapOptions o;
  o.input = path("ccc.tif");
  const grid::TaskMap shortcut = geo::buildTaskMap(o);
  o.nodata = 12345;
  const grid::TaskMap masked = geo::buildTaskMap(o);
  ASSERT_EQ(shortcut.rows(), masked.rows());
  ASSERT_EQ(shortcut.cols(), masked.cols());
  int border_differences = 0;
  for (int r = 0; r < shortcut.rows(); ++r) {
    for (int c = 0; c < shortcut.cols(); ++c) {
      if (shortcut.level({r, c}) == masked.level({r, c})) continue;
      const bool border = r == 0 || c == 0 || r == shortcut.rows() - 1 || c == shortcut.cols() - 1;
      EXPECT_TRUE(border) << "cell " << r << "," << c << " differs inside the map";
      border_differences += border;
    }
  }
  EXPECT_LE(border_differences, shortcut.rows() + shortcut.cols());
}

TEST_F(TaskMapBuilder, UtmZoneOfUtmEpsgFor) {
  EXPECT_EQ(geo::utmEpsgFor(125.4, 43.8), 32651);
  EXPECT_EQ(geo::utmEpsgFor(-47.9, -15.8), 32723);
  EXPECT_EQ(geo::utmEpsgFor(-180.0, 10.0), 32601);
  EXPECT_EQ(geo::utmEpsgFor(179.99, -1.0), 32760);
}

// A small EPSG:4326 raster of ~20 m pixels centred on (lon, lat), all priority II.
std::string geographicRaster(const std::string& file, double lon, double lat) {
  RasterSpec spec;
  spec.cols = 20;
  spec.rows = 20;
  spec.crs = "EPSG:4326";
  const double transform[6] = {lon - 0.0025, 0.00025, 0, lat + 0.0018, 0, -0.00018};
  std::copy(transform, transform + 6, spec.transform);
  writeRaster(file, spec, std::vector<double>(400, 300000));
  return file;
}

TEST_F(TaskMapBuilder, CrsAutoPicksTheUtmZoneOnBothHemispheres) {
  TaskMapOptions o;
  o.input = geographicRaster(path("north.tif"), 125.4, 43.8);
  grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(grid::crsShortName(map.geo().crs_wkt), "EPSG:32651");
  o.input = geographicRaster(path("south.tif"), -47.9, -15.8);
  map = geo::buildTaskMap(o);
  EXPECT_EQ(grid::crsShortName(map.geo().crs_wkt), "EPSG:32723");
  EXPECT_GT(map.taskCellCount(), 50);
}

TEST_F(TaskMapBuilder, CrsAutoIgnoresAWrongZoneInTheInput) {
  // Stored in zone 50 but lying east of 120 E (zone 51): auto uses the area's own zone.
  RasterSpec spec;
  spec.crs = "EPSG:32650";
  spec.transform[0] = 900000;
  spec.transform[3] = 4860000;
  writeRaster(path("zone50.tif"), spec, std::vector<double>(100, 300000));
  TaskMapOptions o;
  o.input = path("zone50.tif");
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(grid::crsShortName(map.geo().crs_wkt), "EPSG:32651");
}

TEST_F(TaskMapBuilder, GeographicAndPreProjectedInputGiveTheSameMap) {
  // Fields of 100 m blocks at random levels, 5 m pixels, in UTM 51N ...
  std::mt19937 rng(7);
  const int n = 240;  // 1.2 km
  const double levels[] = {50000, 150000, 300000, 500000};
  std::vector<int> block(12 * 12);
  for (int& b : block) b = static_cast<int>(rng() % 4);
  std::vector<double> values;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) values.push_back(levels[block[(r / 20) * 12 + c / 20]]);
  }
  RasterSpec spec;
  spec.cols = n;
  spec.rows = n;
  spec.transform[1] = 5;
  spec.transform[5] = -5;
  writeRaster(path("utm.tif"), spec, values);
  // ... and the same data warped to EPSG:4326 at about the same resolution.
  {
    GDALDatasetH src = GDALOpen(path("utm.tif").c_str(), GA_ReadOnly);
    const char* args[] = {"-t_srs",  "EPSG:4326", "-r",         "near", "-tr",
                          "0.00006", "0.000045",  "-dstnodata", "nan",  nullptr};
    GDALWarpAppOptions* warp = GDALWarpAppOptionsNew(const_cast<char**>(args), nullptr);
    GDALDatasetH out = GDALWarp(path("geo.tif").c_str(), nullptr, 1, &src, warp, nullptr);
    ASSERT_NE(out, nullptr);
    GDALClose(out);
    GDALWarpAppOptionsFree(warp);
    GDALClose(src);
  }
  // An AOI well inside both gives both maps the same extent.
  writeFile(path("aoi.geojson"), geoJson({polygonJson(500100, 4798900, 501100, 4799900)}, 32651));
  TaskMapOptions o;
  o.crs = "EPSG:32651";
  o.aoi = path("aoi.geojson");
  o.input = path("utm.tif");
  const grid::TaskMap reference = geo::buildTaskMap(o);
  o.input = path("geo.tif");
  const grid::TaskMap other = geo::buildTaskMap(o);
  ASSERT_EQ(reference.rows(), other.rows());
  ASSERT_EQ(reference.cols(), other.cols());
  EXPECT_EQ(reference.geo().origin_x, other.geo().origin_x);
  int differing = 0;
  for (int r = 0; r < reference.rows(); ++r) {
    for (int c = 0; c < reference.cols(); ++c) {
      if (reference.level({r, c}) == other.level({r, c})) continue;
      ++differing;
      // Only on an edge between classes: some 8-neighbour in the reference has another level.
      bool on_edge = false;
      for (grid::Move m : grid::kAllMoves) {
        const grid::Cell nb = grid::step({r, c}, m);
        on_edge |= reference.inBounds(nb) && reference.level(nb) != reference.level({r, c});
      }
      EXPECT_TRUE(on_edge) << "cell " << r << "," << c << " differs away from any edge";
    }
  }
  EXPECT_LT(differing, reference.cellCount() / 10);
}

TEST_F(TaskMapBuilder, AoiSetsTheExtentAndMasksOutsideCells) {
  std::vector<double> values(20 * 20, 300000);
  utmRaster(values, 20, 20);
  // An L-shaped field: a 200 x 100 m bar plus a 100 x 100 m square below its west end.
  const std::string l_shape =
      "{\"type\":\"Polygon\",\"coordinates\":[[[500005,4799995],[500205,4799995],"
      "[500205,4799895],[500105,4799895],[500105,4799795],[500005,4799795],[500005,4799995]]]}";
  writeFile(path("aoi.geojson"), geoJson({l_shape}, 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.aoi = path("aoi.geojson");
  const grid::TaskMap map = geo::buildTaskMap(o);
  // Cell centres decide. Extent snapped outwards to 20 m: x 500000..500220, y 4799780..4800000.
  EXPECT_EQ(map.geo().origin_x, 500000);
  EXPECT_EQ(map.geo().origin_y, 4800000);
  EXPECT_EQ(map.cols(), 11);
  EXPECT_EQ(map.rows(), 11);
  EXPECT_EQ(map.level({1, 9}), 2);   // in the bar
  EXPECT_EQ(map.level({8, 2}), 2);   // in the square
  EXPECT_EQ(map.level({8, 8}), 0);   // in the notch of the L
  EXPECT_EQ(map.level({0, 10}), 0);  // touched by the boundary, but its centre is outside
  EXPECT_EQ(map.taskCellCount(), 10 * 5 + 5 * 5);
}

TEST_F(TaskMapBuilder, ObstaclesAreBurntInAllTouchedWithBuffer) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);
  writeFile(path("obstacles.geojson"),
            geoJson({polygonJson(500045, 4799955, 500075, 4799925),  // touches 2x2 cells
                     "{\"type\":\"LineString\",\"coordinates\":[[500210,4799810],"
                     "[500390,4799810]]}",         // a tree line in row 9
                     pointJson(500310, 4799690)},  // a pole: one cell
                    32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.obstacles = {path("obstacles.geojson")};
  grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_TRUE(map.isObstacle({2, 2}));
  EXPECT_TRUE(map.isObstacle({3, 3}));
  EXPECT_FALSE(map.isObstacle({4, 4}));
  for (int c = 10; c < 19; ++c) EXPECT_TRUE(map.isObstacle({9, c})) << c;
  EXPECT_TRUE(map.isObstacle({15, 15}));
  EXPECT_FALSE(map.isObstacle({15, 16}));
  const int without_buffer = map.counts().obstacle;
  o.obstacle_buffer = 15;
  map = geo::buildTaskMap(o);
  EXPECT_TRUE(map.isObstacle({15, 16}));  // the pole's 15 m margin reaches the next cells
  EXPECT_TRUE(map.isObstacle({14, 15}));
  EXPECT_GT(map.counts().obstacle, without_buffer + 10);
}

// The only free cell nearest the field's centre is walled in by a ring of obstacles: the home
// base goes where the field can be reached from, not into the pocket.
TEST_F(TaskMapBuilder, TheHomeBaseIsNotPutWhereObstaclesCutItOffFromTheField) {
  std::vector<double> values(20 * 20, 300000);
  values[10 * 20 + 10] = 0;  // (10, 10): below the floor, free ground
  utmRaster(values, 20, 20);
  // Through the centres of rows 9 and 11 and columns 9 and 11, from cell 9 to cell 11.
  writeFile(path("ring.geojson"), geoJson(rectangleSides(500190, 4799810, 500230, 4799770), 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.obstacles = {path("ring.geojson")};
  const grid::TaskMap map = geo::buildTaskMap(o);
  for (const grid::Cell c : {grid::Cell{9, 9}, {9, 11}, {11, 9}, {11, 11}, {10, 9}, {9, 10}}) {
    ASSERT_TRUE(map.isObstacle(c)) << c.row << "," << c.col;
  }
  EXPECT_NE(map.start(), (grid::Cell{10, 10}));
  const grid::Cell s = map.start();
  EXPECT_TRUE(s.row == 0 || s.col == 0 || s.row == 19 || s.col == 19) << s.row << "," << s.col;
}

// All crop, fenced by obstacles inside the grid's edge: no free cell and no edge cell in the
// fenced part, so its task cell nearest the centre becomes the home base.
TEST_F(TaskMapBuilder, AFieldFencedInByObstaclesGetsItsHomeBaseInside) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);
  // Through the centres of rows 2 and 17 and columns 2 and 17.
  writeFile(path("fence.geojson"),
            geoJson(rectangleSides(500050, 4799950, 500350, 4799650), 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.obstacles = {path("fence.geojson")};
  const grid::TaskMap map = geo::buildTaskMap(o);
  ASSERT_TRUE(map.isObstacle({2, 10}));
  ASSERT_TRUE(map.isObstacle({10, 17}));
  const grid::Cell s = map.start();
  EXPECT_TRUE(s.row > 2 && s.row < 17 && s.col > 2 && s.col < 17) << s.row << "," << s.col;
  EXPECT_EQ(map.taskCellCount(), 14 * 14 - 1 + (400 - 16 * 16));  // inside but the base, outside
}

// Obstacles in the wrong file or CRS land nowhere on the map: said, with how far they are.
TEST_F(TaskMapBuilder, ObstaclesThatMissTheMapAreWarnedAbout) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);  // x 500000..500400
  writeFile(path("far.geojson"),
            geoJson({polygonJson(503400, 4799955, 503500, 4799925)}, 32651));  // 3 km east
  TaskMapOptions o = options(path("ccc.tif"));
  o.obstacles = {path("far.geojson")};
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.counts().obstacle, 0);
  ASSERT_EQ(map.metadata().count("warning"), 1u);
  const std::string warning = map.metadata().at("warning");
  EXPECT_NE(warning.find("far.geojson: none of its 1 obstacles is on the task map (the nearest "
                         "part is 3000 m away)"),
            std::string::npos)
      << warning;
}

// A station exactly on a cell line below and right of the raster (UTM 500240, 4799700: two cells
// right of the east edge, five below the south one) grows the grid to hold its cell.
TEST_F(TaskMapBuilder, AStationOnACellLineBeyondTheAreaGetsItsCell) {
  utmRaster(std::vector<double>(10 * 10, 300000), 10, 10);  // x 500000..500200, y ..4799800
  writeFile(path("stations.geojson"), geoJson({pointJson(500240, 4799700)}, 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.station_files = {path("stations.geojson")};
  const grid::TaskMap map = geo::buildTaskMap(o);
  ASSERT_EQ(map.stations().size(), 1u);
  EXPECT_EQ(map.stations()[0], (grid::Cell{map.rows() - 1, map.cols() - 1}));
  EXPECT_EQ(map.rows(), 16);
  EXPECT_EQ(map.cols(), 13);
}

TEST_F(TaskMapBuilder, StationsAndStartArePlacedFromLonLatAndFiles) {
  utmRaster(std::vector<double>(10 * 10, 300000), 10, 10);
  const auto [lon, lat] = utm51ToLonLat(500030, 4799950);                             // cell (2, 1)
  writeFile(path("stations.geojson"), geoJson({pointJson(500170, 4799830)}, 32651));  // (8, 8)
  TaskMapOptions o = options(path("ccc.tif"));
  o.stations = {{lon, lat}};
  o.station_files = {path("stations.geojson")};
  grid::TaskMap map = geo::buildTaskMap(o);
  // Files first, then --station; the first station is the start.
  ASSERT_EQ(map.stations().size(), 2u);
  EXPECT_EQ(map.stations()[0], (grid::Cell{8, 8}));
  EXPECT_EQ(map.stations()[1], (grid::Cell{2, 1}));
  EXPECT_EQ(map.start(), (grid::Cell{8, 8}));
  EXPECT_EQ(map.level({2, 1}), 0);  // a station takes its cell out of the task area
  const auto [start_lon, start_lat] = utm51ToLonLat(500190, 4799990);  // (0, 9)
  o.start = geo::LonLat{start_lon, start_lat};
  map = geo::buildTaskMap(o);
  EXPECT_EQ(map.start(), (grid::Cell{0, 9}));
  EXPECT_EQ(map.metadata().count("warning"), 0u);
  // The points as given, for the missions: the file's station, the --station, the start.
  EXPECT_EQ(map.metadata().at("pads"),
            "500170.000 4799830.000;500030.000 4799950.000;"
            "500190.000 4799990.000");

  // A second station in the first one's cell is one station, and the operator is told.
  const auto [near_lon, near_lat] = utm51ToLonLat(500175, 4799835);  // (8, 8) too
  o.stations.push_back({near_lon, near_lat});
  map = geo::buildTaskMap(o);
  EXPECT_EQ(map.stations().size(), 2u);
  const std::string warning = map.metadata().at("warning");
  EXPECT_NE(warning.find("is in the same cell as " + path("stations.geojson") + ": station 1"),
            std::string::npos)
      << warning;
}

TEST_F(TaskMapBuilder, AoiOnCellMultiplesGivesNoExtraRowOrColumn) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);
  // Edges exactly on the 20 m grid; the AOI goes through WGS84 and back, which moves them by
  // nanometres, and must not add a row or column of empty cells.
  writeFile(path("aoi.geojson"), geoJson({polygonJson(500040, 4799960, 500240, 4799760)}, 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.aoi = path("aoi.geojson");
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.geo().origin_x, 500040);
  EXPECT_EQ(map.geo().origin_y, 4799960);
  EXPECT_EQ(map.cols(), 10);
  EXPECT_EQ(map.rows(), 10);
  EXPECT_EQ(map.taskCellCount(), 100 - 1);  // all but the home base
}

TEST_F(TaskMapBuilder, AoiIsRecordedInTheMapCrsForTheExports) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);
  writeFile(path("aoi.geojson"), geoJson({polygonJson(500045, 4799955, 500235, 4799765)}, 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.aoi = path("aoi.geojson");
  const grid::TaskMap map = geo::buildTaskMap(o);
  const std::string wkt = map.metadata().at("aoi_wkt");
  OGRGeometry* parsed = nullptr;
  ASSERT_EQ(OGRGeometryFactory::createFromWkt(wkt.c_str(), nullptr, &parsed), OGRERR_NONE) << wkt;
  const std::unique_ptr<OGRGeometry> boundary(parsed);
  EXPECT_EQ(wkbFlatten(boundary->getGeometryType()), wkbPolygon);
  OGREnvelope e;
  boundary->getEnvelope(&e);  // metres in the map's CRS, not degrees
  EXPECT_NEAR(e.MinX, 500045, 1e-3);
  EXPECT_NEAR(e.MaxX, 500235, 1e-3);
  EXPECT_NEAR(e.MinY, 4799765, 1e-3);
  EXPECT_NEAR(e.MaxY, 4799955, 1e-3);
  // Without an AOI there is no boundary to record.
  EXPECT_EQ(geo::buildTaskMap(options(path("ccc.tif"))).metadata().count("aoi_wkt"), 0u);
}

// A GeoPackage of fields and buildings must not become one field boundary: the user names the
// layer by exporting it. A package of one layer is read as before.
TEST_F(TaskMapBuilder, AnAoiPackageOfSeveralLayersIsRefusedWithTheirNames) {
  utmRaster(std::vector<double>(20 * 20, 300000), 20, 20);
  writeFile(path("fields.geojson"),
            geoJson({polygonJson(500045, 4799955, 500235, 4799765)}, 32651));
  writeFile(path("sheds.geojson"), geoJson({polygonJson(500300, 4799700, 500350, 4799650)}, 32651));
  const auto append = [&](const std::string& source, const std::string& layer, bool update) {
    std::vector<std::string> args = {"-f", "GPKG", "-nln", layer};
    if (update) args.insert(args.begin(), "-update");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    GDALVectorTranslateOptions* o = GDALVectorTranslateOptionsNew(argv.data(), nullptr);
    GDALDatasetH in = GDALOpenEx(source.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
    GDALDatasetH out = update
                           ? GDALOpenEx(path("both.gpkg").c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE,
                                        nullptr, nullptr, nullptr)
                           : nullptr;
    GDALDatasetH made =
        GDALVectorTranslate(update ? nullptr : path("both.gpkg").c_str(), out, 1, &in, o, nullptr);
    ASSERT_NE(made, nullptr);
    GDALClose(made);
    GDALClose(in);
    GDALVectorTranslateOptionsFree(o);
  };
  append(path("fields.geojson"), "fields", false);
  TaskMapOptions o = options(path("ccc.tif"));
  o.aoi = path("fields.geojson");
  const int field_cells = geo::buildTaskMap(o).taskCellCount();
  o.aoi = path("both.gpkg");
  EXPECT_EQ(geo::buildTaskMap(o).taskCellCount(), field_cells);  // one layer: the field
  append(path("sheds.geojson"), "sheds", true);
  try {
    geo::buildTaskMap(o);
    FAIL() << "a two-layer package was taken as one boundary";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("holds 2 layers (fields, sheds)"), std::string::npos) << message;
    EXPECT_NE(message.find("ogr2ogr"), std::string::npos) << message;
  }
  // As obstacles the same package would burn the field itself out: refused the same way.
  o.aoi = path("fields.geojson");
  o.obstacles = {path("both.gpkg")};
  try {
    geo::buildTaskMap(o);
    FAIL() << "a two-layer package was burnt in as obstacles";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds 2 layers (fields, sheds)"), std::string::npos)
        << e.what();
  }
}

TEST_F(TaskMapBuilder, StationOrStartBesideTheAreaGrowsTheGrid) {
  utmRaster(std::vector<double>(40 * 40, 300000), 40, 40);
  writeFile(path("aoi.geojson"), geoJson({polygonJson(500000, 4800000, 500200, 4799800)}, 32651));
  TaskMapOptions o = options(path("ccc.tif"));
  o.aoi = path("aoi.geojson");
  // A yard 110 m east of the field (the raster covers it), a take-off point 50 m north of the
  // raster itself (no data there).
  writeFile(path("stations.geojson"), geoJson({pointJson(500310, 4799890)}, 32651));
  o.station_files = {path("stations.geojson")};
  const auto [lon, lat] = utm51ToLonLat(500090, 4800050);
  o.start = geo::LonLat{lon, lat};
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.geo().origin_x, 500000);
  EXPECT_EQ(map.geo().origin_y, 4800060);  // three rows added to the north
  EXPECT_EQ(map.cols(), 16);                // col 15 holds the station
  EXPECT_EQ(map.rows(), 13);
  ASSERT_EQ(map.stations().size(), 1u);
  EXPECT_EQ(map.stations()[0], (grid::Cell{8, 15}));
  EXPECT_EQ(map.start(), (grid::Cell{0, 4}));
  // The field is what it was: the cells outside the AOI are non-task.
  EXPECT_EQ(map.taskCellCount(), 100);
  EXPECT_EQ(map.level({5, 12}), 0);
  EXPECT_EQ(map.level({1, 4}), 0);

  // Without an AOI the data trim keeps them too.
  o.aoi.clear();
  const grid::TaskMap trimmed = geo::buildTaskMap(o);
  EXPECT_TRUE(trimmed.inBounds(trimmed.start()));
  EXPECT_EQ(trimmed.geo().cellCenter(trimmed.start()).y, 4800050);

  // Far away it is a mistake, said as such.
  writeFile(path("stations.geojson"), geoJson({pointJson(502500, 4799890)}, 32651));
  o.aoi = path("aoi.geojson");
  try {
    geo::buildTaskMap(o);
    FAIL() << "a station 2.3 km away was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 1000 m from the area"), std::string::npos)
        << e.what();
  }
}

TEST_F(TaskMapBuilder, ScaleAndOffsetOptionsGivePhysicalValues) {
  // Stored as CCC / 1000 - 10, so 310 is 320000 (level II) once scaled.
  std::vector<double> values(10 * 10, 310);
  for (int c = 0; c < 10; ++c) values[c] = 500;  // row 0: 510000, level I
  TaskMapOptions o = options(utmRaster(values, 10, 10));
  EXPECT_THROW(geo::buildTaskMap(o), InputError);  // 310 is below the paper's floor
  o.scale = 1000;
  o.offset = 10000;
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.level({5, 5}), 2);
  EXPECT_EQ(map.level({0, 3}), 1);
  EXPECT_EQ(map.metadata().at("scale_override"), "1000");
}

// A grid whose metre is not a ground metre at the field would space passes and dose litres
// wrongly: the next UTM zone is true to scale within 2 %, Web Mercator (1.38 at 43 N) and a
// zone far away are refused, by the factor.
TEST_F(TaskMapBuilder, AGridOffScaleAtTheFieldIsRefused) {
  utmRaster(std::vector<double>(10 * 10, 300000), 10, 10);  // zone 51, 123 E
  TaskMapOptions o = options(path("ccc.tif"));
  o.crs = "EPSG:32652";  // the next zone: fine
  EXPECT_EQ(geo::buildTaskMap(o).metadata().count("warning"), 0u);
  for (const char* crs : {"EPSG:3857", "EPSG:32601"}) {
    o.crs = crs;
    const std::string message = messageOf([&] { geo::buildTaskMap(o); });
    EXPECT_NE(
        message.find(std::string("--crs ") + crs + ": at the field one ground metre spans 1."),
        std::string::npos)
        << crs << ": " << message;
    EXPECT_NE(message.find("use --crs auto"), std::string::npos) << message;
  }
}

TEST_F(TaskMapBuilder, SmallPatchesMergeIntoTheirNeighbourOrDrop) {
  std::vector<double> values(10 * 10, 300000);  // level II
  values[2 * 10 + 2] = 500000;                  // a one-cell level-I speck inside it
  for (int c = 6; c < 10; ++c) {
    for (int r = 6; r < 10; ++r) values[r * 10 + c] = 50000;  // non-task corner ...
  }
  values[8 * 10 + 8] = 150000;  // ... with an isolated level-III speck in it
  TaskMapOptions o = options(utmRaster(values, 10, 10));
  grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.level({2, 2}), 1);
  EXPECT_EQ(map.level({8, 8}), 3);
  o.min_patch_cells = 3;
  map = geo::buildTaskMap(o);
  EXPECT_EQ(map.level({2, 2}), 2);  // merged into the surrounding level
  EXPECT_EQ(map.level({8, 8}), 0);  // no priority neighbour: dropped
  EXPECT_EQ(map.metadata().at("patches_merged"), "2");
  EXPECT_EQ(map.counts().per_level[1], 100 - 16 - 0);
}

// Reflectance bands at 20 m: B4, B5, B6, B8A, as 0..1 floats or UInt16 x10000.
struct BandSet {
  std::string b4, b5, b6, b8a;
};

TEST_F(TaskMapBuilder, IntegerReflectanceGivesTheSameIndexAsFractions) {
  std::mt19937 rng(11);
  const int n = 12;
  std::vector<int> b4(n * n), b5(n * n), b6(n * n), b8a(n * n);
  for (int i = 0; i < n * n; ++i) {
    b4[i] = 300 + static_cast<int>(rng() % 400);
    b5[i] = b4[i] + 200 + static_cast<int>(rng() % 800);
    b6[i] = b5[i] + 300 + static_cast<int>(rng() % 1500);
    b8a[i] = b6[i] + 500 + static_cast<int>(rng() % 3000);
  }
  auto write = [&](const std::string& name, const std::vector<int>& dn, bool integer) {
    RasterSpec spec;
    spec.cols = n;
    spec.rows = n;
    spec.type = integer ? GDT_UInt16 : GDT_Float32;
    std::vector<double> values;
    for (int v : dn) values.push_back(integer ? v : v / 10000.0);
    writeRaster(path(name), spec, values);
    return path(name);
  };
  for (auto index : {geo::ChlorophyllIndex::CIRedEdge, geo::ChlorophyllIndex::NDRE,
                     geo::ChlorophyllIndex::NDVI, geo::ChlorophyllIndex::MTCI}) {
    std::vector<grid::TaskMap> maps;
    for (bool integer : {false, true}) {
      const std::string tag = integer ? "_u16.tif" : "_f32.tif";
      TaskMapOptions o;
      o.crs = "EPSG:32651";
      o.index = index;
      o.b4 = {write("b4" + tag, b4, integer), 1};
      o.b5 = {write("b5" + tag, b5, integer), 1};
      o.b6 = {write("b6" + tag, b6, integer), 1};
      o.b8 = {write("b8" + tag, b8a, integer), 1};
      o.b8a = o.b8;
      o.quantiles = true;
      maps.push_back(geo::buildTaskMap(o));
    }
    EXPECT_EQ(maps[0], maps[1]) << geo::indexName(index);
    EXPECT_EQ(maps[0].metadata().at("thresholds"), maps[1].metadata().at("thresholds"))
        << geo::indexName(index);
    // Every cell is a task cell except the home base: with no station and no free cell, the
    // grid-edge cell nearest the field's centre (the first of the tied ones in row order).
    EXPECT_EQ(maps[0].start(), (grid::Cell{0, (n - 1) / 2}));
    EXPECT_EQ(maps[0].taskCellCount(), n * n - 1);
  }
}

// A boundary only half over the raster: the route over the imaged half would be complete, so
// the map says how much of the field has no value and is left out; a boundary inside it, not.
TEST_F(TaskMapBuilder, AFieldHalfOutsideTheRasterIsAWarning) {
  TaskMapOptions o = options(utmRaster(std::vector<double>(10 * 10, 300000), 10, 10));
  writeFile(path("inside.geojson"),
            geoJson({polygonJson(500000, 4799800, 500200, 4800000)}, 32651));
  o.aoi = path("inside.geojson");
  EXPECT_EQ(geo::buildTaskMap(o).metadata().count("warning"), 0u);
  writeFile(path("half.geojson"), geoJson({polygonJson(500100, 4799800, 500300, 4800000)}, 32651));
  o.aoi = path("half.geojson");
  const grid::TaskMap half = geo::buildTaskMap(o);
  ASSERT_EQ(half.metadata().count("warning"), 1u);
  EXPECT_NE(half.metadata().at("warning").find("50.0 % of the field (2.00 ha) has no usable value"),
            std::string::npos)
      << half.metadata().at("warning");
}

// Options whose effect would silently vanish are named: a floor beside fixed thresholds (which
// carry their own), and a patch size that removes every task cell.
TEST_F(TaskMapBuilder, AFloorBesideThresholdsAndAPatchSizeThatEmptiesTheMapAreNamed) {
  TaskMapOptions o = options(utmRaster(std::vector<double>(10 * 10, 300000), 10, 10));
  o.floor = 200000;
  o.thresholds = {100000, 230000, 410000, kInf};
  std::string message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--floor 200000: a floor applies to --quantiles"), std::string::npos)
      << message;
  o = options(path("ccc.tif"));
  o.min_patch_cells = 1000;  // the whole level-II field is 100 cells
  message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--min-patch-cells 1000: every priority patch is smaller"),
            std::string::npos)
      << message;
}

// A field whose red-edge index is that of bare soil still gets its quantile levels, with a
// warning that they rank noise; the same field in leaf gets none.
TEST_F(TaskMapBuilder, ABareFieldIsClassifiedWithAWarning) {
  const int n = 6;
  RasterSpec spec;
  spec.cols = n;
  spec.rows = n;
  writeRaster(path("b5.tif"), spec, std::vector<double>(n * n, 0.1));
  for (const auto& [nir_base, bare] : {std::pair{0.12, true}, std::pair{0.3, false}}) {
    std::vector<double> nir;
    for (int i = 0; i < n * n; ++i) nir.push_back(nir_base + 0.001 * (i % 7));
    writeRaster(path("b8a.tif"), spec, nir);
    TaskMapOptions o;
    o.crs = "EPSG:32651";
    o.index = geo::ChlorophyllIndex::CIRedEdge;
    o.b5 = {path("b5.tif"), 1};
    o.b8a = {path("b8a.tif"), 1};
    o.quantiles = true;
    const grid::TaskMap map = geo::buildTaskMap(o);
    EXPECT_EQ(map.taskCellCount(), n * n - 1);
    const auto warning = map.metadata().find("warning");
    const bool warned = warning != map.metadata().end() &&
                        warning->second.find("little green canopy") != std::string::npos;
    EXPECT_EQ(warned, bare) << nir_base;
    if (bare) {
      EXPECT_NE(warning->second.find("the field's median cire is 0.2"), std::string::npos)
          << warning->second;
    }
  }
}

TEST_F(TaskMapBuilder, CiRedEdgeValuesAndMixedResolutionBands) {
  // B5 at 20 m = 0.1 everywhere; B8A at 10 m so that each 20 m cell's mean gives CIred-edge
  // 0.5 (west half) or 2.5 (east half). Thresholds 0,1,2,inf: levels II (west) and I (east).
  RasterSpec b5;
  b5.cols = 4;
  b5.rows = 2;
  writeRaster(path("b5.tif"), b5, std::vector<double>(8, 0.1));
  RasterSpec b8a;
  b8a.cols = 8;
  b8a.rows = 4;
  b8a.transform[1] = 10;
  b8a.transform[5] = -10;
  std::vector<double> nir;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 8; ++c) nir.push_back(c < 4 ? (c % 2 ? 0.14 : 0.16) : 0.35);
  }
  writeRaster(path("b8a.tif"), b8a, nir);
  TaskMapOptions o;
  o.crs = "EPSG:32651";
  o.index = geo::ChlorophyllIndex::CIRedEdge;
  o.b5 = {path("b5.tif"), 1};
  o.b8a = {path("b8a.tif"), 1};
  o.levels = 2;
  o.thresholds = {0, 1, kInf};
  const auto [lon, lat] = utm51ToLonLat(500070, 4799970);  // a station in cell (1, 3)
  o.stations = {{lon, lat}};
  const grid::TaskMap map = geo::buildTaskMap(o);
  EXPECT_EQ(map.start(), (grid::Cell{1, 3}));
  ASSERT_EQ(map.rows(), 2);
  ASSERT_EQ(map.cols(), 4);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(map.level({r, 0}), 2);
    EXPECT_EQ(map.level({r, 1}), 2);
    EXPECT_EQ(map.level({r, 2}), 1);
  }
  EXPECT_EQ(map.level({0, 3}), 1);
}

TEST_F(TaskMapBuilder, ErrorsAreInputErrorsOnOneLine) {
  utmRaster(std::vector<double>(100, 300000), 10, 10);
  TaskMapOptions o = options(path("ccc.tif"));
  o.thresholds = {1, 2};
  try {
    geo::buildTaskMap(o);
    FAIL() << "wrong threshold count accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_NE(message.find("--thresholds"), std::string::npos) << message;
  }
  o.thresholds = {};
  o.index = geo::ChlorophyllIndex::MTCI;
  o.b4 = {path("ccc.tif"), 1};
  EXPECT_THROW(geo::buildTaskMap(o), InputError);  // missing --b5/--b6
  EXPECT_THROW(geo::parseBandSource(":3", "--b5"), InputError);
  EXPECT_EQ(geo::parseBandSource("stack.tif:4", "--b5").band, 4);
  EXPECT_EQ(geo::parseBandSource("C:/x.tif", "--b5").path, "C:/x.tif");
  EXPECT_THROW(geo::parseLonLat("125.3", "--station"), InputError);
  EXPECT_THROW(geo::parseLonLat("200,10", "--station"), InputError);
  EXPECT_THROW(geo::parseThresholds("1,x,3", "--thresholds"), InputError);
  EXPECT_TRUE(std::isinf(geo::parseThresholds("1,2,inf", "--thresholds").back()));
}

}  // namespace
}  // namespace hcpp::testing
