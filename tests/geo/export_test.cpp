#include "geo/export.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "../scratch_dir.h"
#include "geo/export_crs.h"
#include "geo/export_legs.h"
#include "geo/sorties.h"
#include "geo/station_pads.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "route_test_util.h"

namespace hcpp::geo {
namespace {

namespace fs = std::filesystem;
using grid::Cell;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    GDALAllRegister();
    dir_ = testing::scratchDirFor("hcpp_export_");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    map_ = grid::parseMap(testing::kFieldMapText, "field.map");
    route_ = testing::walkRoute(map_, testing::fieldWaypoints());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> filesInDir() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  ExportResult run(const std::string& name, ExportFormat format, bool footprints = false,
                   bool simplify = false) {
    ExportOptions options;
    options.format = format;
    options.footprints = footprints;
    options.simplify = simplify;
    return exportRoute(map_, route_, path(name), options);
  }

  fs::path dir_;
  grid::TaskMap map_{1, 1};
  grid::Route route_;
};

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(ds); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

Dataset openVector(const std::string& path) {
  return Dataset(
      GDALDataset::FromHandle(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
}

// Sums the numeric properties of a layer's flight-path features (role "path").
std::map<std::string, double> pathSums(OGRLayer* layer, int* path_features = nullptr) {
  std::map<std::string, double> sums;
  int count = 0;
  layer->ResetReading();
  for (auto& feature : *layer) {
    if (std::string(feature->GetFieldAsString("role")) != "path") continue;
    ++count;
    for (const char* field : {"steps", "covered", "repeats", "recharges", "length_m", "energy"}) {
      sums[field] += feature->GetFieldAsDouble(field);
    }
  }
  if (path_features) *path_features = count;
  return sums;
}

void expectSumsMatchMetrics(const std::map<std::string, double>& sums,
                            const grid::RouteMetrics& m) {
  EXPECT_EQ(sums.at("steps"), m.path_length);
  EXPECT_EQ(sums.at("covered"), m.covered);
  EXPECT_EQ(sums.at("repeats"), m.repeats);
  EXPECT_EQ(sums.at("recharges"), m.recharges);
  EXPECT_NEAR(sums.at("length_m"), m.distance_m, 1e-6);
  EXPECT_NEAR(sums.at("energy"), m.energy_used, 1e-6);
}

// The length of segment a-b (grid coordinates) inside cell c's square, by Liang-Barsky clipping.
double lengthInsideCell(GridPoint a, GridPoint b, Cell c) {
  const double dr = b.row - a.row, dc = b.col - a.col;
  double t0 = 0, t1 = 1;
  // Keeps the part where p * t <= q.
  const auto clip = [&](double p, double q) {
    if (p == 0) return q >= 0;
    const double t = q / p;
    if (p < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    return t0 <= t1;
  };
  const bool inside = clip(-dr, a.row - (c.row - 0.5)) && clip(dr, c.row + 0.5 - a.row) &&
                      clip(-dc, a.col - (c.col - 0.5)) && clip(dc, c.col + 0.5 - a.col);
  return inside ? (t1 - t0) * std::hypot(dr, dc) : 0.0;
}

double segmentLength(GridPoint a, GridPoint b) {
  return std::hypot(b.row - a.row, b.col - a.col);
}

// How much of segment a-b lies outside every one of `cells` (their squares only touch).
double lengthOutside(GridPoint a, GridPoint b, const std::set<Cell>& cells) {
  double inside = 0;
  for (Cell c : cells) inside += lengthInsideCell(a, b, c);
  return segmentLength(a, b) - inside;
}

// On the boundary of cell c's square: on an edge, or a corner.
bool onEdgeOf(GridPoint p, Cell c, double tolerance = 1e-9) {
  const double d = std::max(std::abs(p.row - c.row), std::abs(p.col - c.col));
  return std::abs(d - 0.5) <= tolerance;
}

double distanceToSegment(GridPoint p, GridPoint a, GridPoint b) {
  const double dr = b.row - a.row, dc = b.col - a.col;
  const double length2 = dr * dr + dc * dc;
  double t = length2 > 0 ? ((p.row - a.row) * dr + (p.col - a.col) * dc) / length2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(a.row + t * dr - p.row, a.col + t * dc - p.col);
}

std::set<Cell> sprayedCells(const grid::Route& route, int first = 0, int count = -1) {
  std::set<Cell> cells;
  const int end = count < 0 ? static_cast<int>(route.steps.size()) : first + count;
  for (int s = first; s < end; ++s) {
    if (route.steps[s].event == grid::StepEvent::Cover) cells.insert(route.steps[s].cell);
  }
  return cells;
}

// The cell a flight ends over when its last move sprays it (the sprayer then stops at its
// centre, the end of the flight).
std::optional<Cell> sprayedEnd(const grid::Route& route, int last_step) {
  const grid::RouteStep& step = route.steps.at(last_step);
  if (step.event != grid::StepEvent::Cover) return std::nullopt;
  return step.cell;
}

// A mission file read back: its items and home, positions in the task map's grid coordinates.
struct MissionItemRead {
  int command = 0;
  double param1 = 0, param2 = 0;
  bool has_position = false;
  GridPoint at;
};
struct MissionRead {
  GridPoint home;
  std::vector<MissionItemRead> items;
};

GridPoint toGridPoint(const grid::TaskMap& map, const Wgs84Transform& wgs84, double lat,
                      double lon) {
  const grid::PointXY xy = wgs84.toGrid({lon, lat});
  const grid::GeoRef& geo = map.geo();
  return {(geo.origin_y - xy.y) / geo.cell_size - 0.5, (xy.x - geo.origin_x) / geo.cell_size - 0.5};
}

MissionRead readMission(const grid::TaskMap& map, const std::string& file, ExportFormat format) {
  const Wgs84Transform wgs84(map, "test");
  MissionRead mission;
  const auto positioned = [](int command) {
    return command == 16 || command == 21 || command == 22;
  };
  if (format == ExportFormat::Plan) {
    const nlohmann::json plan = nlohmann::json::parse(readText(file));
    const nlohmann::json& home = plan.at("mission").at("plannedHomePosition");
    mission.home = toGridPoint(map, wgs84, home.at(0), home.at(1));
    for (const nlohmann::json& item : plan.at("mission").at("items")) {
      MissionItemRead read;
      read.command = item.at("command");
      const nlohmann::json& params = item.at("params");
      read.param1 = params.at(0).is_null() ? 0.0 : params.at(0).get<double>();
      read.param2 = params.at(1).is_null() ? 0.0 : params.at(1).get<double>();
      read.has_position = positioned(read.command);
      if (read.has_position) read.at = toGridPoint(map, wgs84, params.at(4), params.at(5));
      mission.items.push_back(read);
    }
  } else {
    std::istringstream in(readText(file));
    std::string line;
    std::getline(in, line);  // header
    for (int index = 0; std::getline(in, line); ++index) {
      std::vector<std::string> f;
      std::stringstream split(line);
      for (std::string field; std::getline(split, field, '\t');) f.push_back(field);
      const GridPoint at = toGridPoint(map, wgs84, std::stod(f.at(8)), std::stod(f.at(9)));
      if (index == 0) {
        mission.home = at;
        continue;
      }
      MissionItemRead read;
      read.command = std::stoi(f.at(3));
      read.param1 = std::stod(f.at(4));
      read.param2 = std::stod(f.at(5));
      read.has_position = positioned(read.command);
      read.at = at;
      mission.items.push_back(read);
    }
  }
  return mission;
}

bool isSprayOn(const MissionItemRead& item) {
  return (item.command == 183 && item.param2 == 1900) || (item.command == 216 && item.param1 == 1);
}
bool isSprayOff(const MissionItemRead& item) {
  return (item.command == 183 && item.param2 == 1100) || (item.command == 216 && item.param1 == 0);
}

// The segments flown with the sprayer on. A DO_ command runs when the NAV item before it is
// reached, so the state after the DO_ items that follow a waypoint holds until the next one.
struct SprayedPath {
  std::vector<std::pair<GridPoint, GridPoint>> segments;
  std::vector<GridPoint> switch_on;   // where the sprayer is switched on
  std::vector<GridPoint> switch_off;  // and off
};

SprayedPath sprayedPath(const MissionRead& mission) {
  SprayedPath path;
  bool spraying = false;
  std::optional<GridPoint> at;
  for (const MissionItemRead& item : mission.items) {
    if (isSprayOn(item) || isSprayOff(item)) {
      EXPECT_TRUE(at.has_value()) << "a spray switch before any waypoint";
      if (at) (isSprayOn(item) ? path.switch_on : path.switch_off).push_back(*at);
      spraying = isSprayOn(item);
    } else if (item.has_position) {
      if (spraying && at) path.segments.emplace_back(*at, item.at);
      at = item.at;
    }
  }
  EXPECT_FALSE(spraying) << "the mission ends with the sprayer on";
  return path;
}

// Every sprayed stretch of a mission lies inside the sprayed cells, every sprayed cell is flown
// over with the sprayer on, and the sprayer switches on the edges of sprayed cells, except that
// it goes off at `end`'s centre: the last cell when the flight ends just after spraying it.
void expectSprayingExactlyOverCells(const MissionRead& mission, const std::set<Cell>& cells,
                                    std::optional<Cell> end = std::nullopt) {
  const SprayedPath path = sprayedPath(mission);
  constexpr double kTolerance = 1e-4;  // cells: PROJ round trip of 20 m cells, well under 1 mm
  for (const auto& [a, b] : path.segments) {
    EXPECT_LT(lengthOutside(a, b, cells), kTolerance)
        << "sprayed outside the cells from (" << a.row << ", " << a.col << ") to (" << b.row << ", "
        << b.col << ")";
  }
  for (Cell c : cells) {
    double nearest = 1e9;
    for (const auto& [a, b] : path.segments) {
      nearest = std::min(nearest, distanceToSegment(centreOf(c), a, b));
    }
    EXPECT_LT(nearest, kTolerance) << "cell " << c.row << "," << c.col << " is not sprayed";
  }
  EXPECT_EQ(path.switch_on.size(), path.switch_off.size());
  for (const std::vector<GridPoint>* switches : {&path.switch_on, &path.switch_off}) {
    for (std::size_t i = 0; i < switches->size(); ++i) {
      const GridPoint p = (*switches)[i];
      const bool last_off = switches == &path.switch_off && i + 1 == switches->size();
      if (last_off && end) {
        EXPECT_LT(segmentLength(p, centreOf(*end)), kTolerance);
        continue;
      }
      bool on_edge = false;
      for (Cell c : cells) on_edge = on_edge || onEdgeOf(p, c, kTolerance);
      EXPECT_TRUE(on_edge) << "spray switch at (" << p.row << ", " << p.col << ")";
    }
  }
}

TEST_F(ExportTest, LegsSplitAtKindChangesAndAddUpToTheMetrics) {
  ASSERT_EQ(route_.metrics.recharges, 1);
  ASSERT_EQ(route_.metrics.repeats, 2);
  for (bool simplify : {false, true}) {
    const std::vector<RouteLeg> legs = splitRouteIntoLegs(map_, route_, 4.0, simplify);
    int steps = 0, covered = 0, repeats = 0, recharges = 0;
    double length = 0, energy = 0;
    for (std::size_t i = 0; i < legs.size(); ++i) {
      const RouteLeg& leg = legs[i];
      steps += leg.step_count;
      covered += leg.covered;
      repeats += leg.repeats;
      recharges += leg.recharges;
      length += leg.length_m;
      energy += leg.energy;
      if (leg.recharges) {
        // The recharging move closes the flight to the station, in the segment before it.
        const Cell station = route_.steps[leg.first_step + leg.step_count - 1].cell;
        EXPECT_TRUE(map_.isStation(station));
        EXPECT_EQ(leg.vertices.back(), centreOf(station));
        EXPECT_EQ(leg.kind, LegKind::ToStation);
        EXPECT_EQ(leg.segment, 0);
        EXPECT_GT(leg.step_count, 1);
      }
      if (i > 0) {
        EXPECT_EQ(leg.vertices.front(), legs[i - 1].vertices.back());
        EXPECT_DOUBLE_EQ(leg.start_s, legs[i - 1].end_s);
      }
      if (leg.step_count > 0) {
        EXPECT_EQ(leg.spray, leg.covered == leg.step_count);
      } else {
        // A lead-in: the half move from a take-off to the first sprayed cell's edge.
        EXPECT_FALSE(leg.spray);
        ASSERT_LT(i + 1, legs.size());
        EXPECT_TRUE(legs[i + 1].spray);
        EXPECT_EQ(leg.vertices.size(), 2u);
      }
    }
    EXPECT_EQ(steps, route_.metrics.path_length);
    EXPECT_EQ(covered, route_.metrics.covered);
    EXPECT_EQ(repeats, route_.metrics.repeats);
    EXPECT_EQ(recharges, route_.metrics.recharges);
    EXPECT_NEAR(length, route_.metrics.distance_m, 1e-9);
    EXPECT_NEAR(energy, route_.metrics.energy_used, 1e-9);
    EXPECT_NEAR(legs.back().end_s, route_.metrics.distance_m / 4.0, 1e-9);
  }
  const std::vector<RouteLeg> full = splitRouteIntoLegs(map_, route_, 4.0, false);
  const std::vector<RouteLeg> simple = splitRouteIntoLegs(map_, route_, 4.0, true);
  ASSERT_EQ(full.size(), simple.size());
  std::size_t full_vertices = 0, simple_vertices = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    full_vertices += full[i].vertices.size();
    simple_vertices += simple[i].vertices.size();
    EXPECT_EQ(full[i].vertices.front(), simple[i].vertices.front());
    EXPECT_EQ(full[i].vertices.back(), simple[i].vertices.back());
  }
  EXPECT_LT(simple_vertices, full_vertices);
  // The kinds the paper colours differently all occur on this route.
  std::set<LegKind> kinds;
  for (const RouteLeg& leg : full) kinds.insert(leg.kind);
  EXPECT_EQ(kinds, (std::set<LegKind>{LegKind::Outbound, LegKind::ToStation, LegKind::FromStation,
                                      LegKind::AfterRecharge, LegKind::Repeat}));
}

// The pads the taskmap builder records: found by the cell they lie in, none in other cells or
// on a map without them, and a damaged list is refused naming the key.
TEST(StationPads, FoundByTheirCellAndADamagedListIsRefused) {
  grid::TaskMap map = grid::parseMap(testing::kFieldMapText, "field.map");
  const grid::Cell station = map.stations().at(0);
  EXPECT_FALSE(padIn(map, station).has_value());  // an older or hand-written map
  grid::PointXY inside = map.geo().cellCenter(station);
  inside.x += 0.3 * map.geo().cell_size;
  inside.y -= 0.2 * map.geo().cell_size;
  const grid::PointXY elsewhere = map.geo().cellCenter({station.row + 2, station.col + 2});
  map.metadata()[kPadsMetadataKey] = padsMetadataValue({elsewhere, inside});
  const std::optional<grid::PointXY> pad = padIn(map, station);
  ASSERT_TRUE(pad.has_value());
  EXPECT_NEAR(pad->x, inside.x, 1e-3);
  EXPECT_NEAR(pad->y, inside.y, 1e-3);
  EXPECT_FALSE(padIn(map, {station.row + 1, station.col}).has_value());
  for (const char* damaged : {"12 34;56", "x y", "12;34", "12 34 56"}) {
    map.metadata()[kPadsMetadataKey] = damaged;
    try {
      padIn(map, station);
      ADD_FAILURE() << damaged;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'pads'"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ExportTest, CellCentresRoundTripThroughWgs84WithinOneCentimetre) {
  const Wgs84Transform transform(map_, "test");
  OGRSpatialReference utm, wgs84;
  utm.importFromEPSG(32651);
  wgs84.importFromEPSG(4326);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> back(
      OGRCreateCoordinateTransformation(&wgs84, &utm));
  for (Cell c : {Cell{0, 0}, Cell{5, 9}, Cell{9, 9}}) {
    const LonLat ll = transform.cellCentre(c);
    EXPECT_NEAR(ll.lon, 123.0, 0.01);  // UTM 51N's central meridian is 123 E
    EXPECT_NEAR(ll.lat, 43.35, 0.01);
    double x = ll.lon, y = ll.lat;
    ASSERT_TRUE(back->Transform(1, &x, &y));
    const grid::PointXY centre = map_.geo().cellCenter(c);
    EXPECT_LT(std::hypot(x - centre.x, y - centre.y), 0.01);
  }
}

TEST_F(ExportTest, GeoJsonIsRfc7946WithPathsPointsAndFootprints) {
  const ExportResult result = run("route.geojson", ExportFormat::GeoJson, /*footprints=*/true);
  const std::vector<RouteLeg> legs = splitRouteIntoLegs(map_, route_, 4.0, false);
  const int expected = static_cast<int>(legs.size()) + 1 /*station*/ + 2 /*start, end*/ +
                       route_.metrics.covered /*footprints*/;
  EXPECT_EQ(result.features, expected);
  EXPECT_EQ(filesInDir(), (std::vector<std::string>{"route.footprints.qml", "route.geojson",
                                                    "route.points.qml", "route.qml"}));
  EXPECT_EQ(result.files,
            (std::vector<std::string>{path("route.geojson"), path("route.qml"),
                                      path("route.points.qml"), path("route.footprints.qml")}));

  const std::string text = readText(path("route.geojson"));
  EXPECT_EQ(text.find("\"crs\""), std::string::npos);  // RFC 7946: no crs member
  // Every coordinate has at least 7 decimals (about 1 cm).
  const std::regex number(R"(\[ (-?\d+)\.(\d+), (-?\d+)\.(\d+) \])");
  int coordinates = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it) {
    EXPECT_GE((*it)[2].length(), 7);
    EXPECT_GE((*it)[4].length(), 7);
    ++coordinates;
  }
  EXPECT_GT(coordinates, 50);

  Dataset ds = openVector(path("route.geojson"));
  ASSERT_TRUE(ds);
  ASSERT_EQ(ds->GetLayerCount(), 1);
  OGRLayer* layer = ds->GetLayer(0);
  EXPECT_EQ(layer->GetFeatureCount(), expected);
  ASSERT_NE(layer->GetSpatialRef(), nullptr);
  EXPECT_TRUE(layer->GetSpatialRef()->IsGeographic());
  EXPECT_STREQ(layer->GetSpatialRef()->GetAuthorityCode(nullptr), "4326");
  int path_features = 0;
  expectSumsMatchMetrics(pathSums(layer, &path_features), route_.metrics);
  EXPECT_EQ(path_features, static_cast<int>(legs.size()));

  // Read back, the path vertices (cell centres and edge points) project back within 1 cm.
  OGRSpatialReference utm, wgs84;
  utm.importFromEPSG(32651);
  wgs84.importFromEPSG(4326);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> back(
      OGRCreateCoordinateTransformation(&wgs84, &utm));
  std::map<std::string, int> roles;
  layer->ResetReading();
  for (auto& feature : *layer) {
    const std::string role = feature->GetFieldAsString("role");
    roles[role] += 1;
    if (role != "path") continue;
    const RouteLeg& leg = legs.at(feature->GetFieldAsInteger("leg"));
    const auto* line = feature->GetGeometryRef()->toLineString();
    ASSERT_EQ(line->getNumPoints(), static_cast<int>(leg.vertices.size()));
    for (int i = 0; i < line->getNumPoints(); ++i) {
      double x = line->getX(i), y = line->getY(i);
      ASSERT_TRUE(back->Transform(1, &x, &y));
      const grid::PointXY vertex = mapPoint(map_.geo(), leg.vertices[i]);
      EXPECT_LT(std::hypot(x - vertex.x, y - vertex.y), 0.01);
    }
  }
  EXPECT_EQ(roles["station"], 1);
  EXPECT_EQ(roles["start"], 1);
  EXPECT_EQ(roles["end"], 1);
  EXPECT_EQ(roles["footprint"], route_.metrics.covered);
}

TEST_F(ExportTest, SimplifiedGeoJsonHasFewerVerticesAndTheSameSums) {
  run("full.geojson", ExportFormat::GeoJson);
  run("simple.geojson", ExportFormat::GeoJson, false, /*simplify=*/true);
  const auto vertices = [](OGRLayer* layer) {
    int total = 0;
    for (auto& feature : *layer) {
      if (std::string(feature->GetFieldAsString("role")) != "path") continue;
      total += feature->GetGeometryRef()->toLineString()->getNumPoints();
    }
    return total;
  };
  Dataset full = openVector(path("full.geojson"));
  Dataset simple = openVector(path("simple.geojson"));
  ASSERT_TRUE(full && simple);
  EXPECT_LT(vertices(simple->GetLayer(0)), vertices(full->GetLayer(0)));
  expectSumsMatchMetrics(pathSums(simple->GetLayer(0)), route_.metrics);
  EXPECT_EQ(simple->GetLayer(0)->GetFeatureCount(), full->GetLayer(0)->GetFeatureCount());
}

TEST_F(ExportTest, KmlCarriesThePaperColoursAndPlacemarks) {
  const ExportResult result = run("route.kml", ExportFormat::Kml);
  const std::string text = readText(path("route.kml"));
  // KML colours are aabbggrr: yellow outbound, green after recharge, red repeats.
  EXPECT_NE(text.find("<Style id=\"outbound_spray\">"), std::string::npos);
  EXPECT_NE(text.find("ff00d7ff"), std::string::npos);
  EXPECT_NE(text.find("ff28aa00"), std::string::npos);
  EXPECT_NE(text.find("ff0000e6"), std::string::npos);
  EXPECT_NE(text.find("<styleUrl>#repeat_transit</styleUrl>"), std::string::npos);
  EXPECT_NE(text.find("<styleUrl>#station</styleUrl>"), std::string::npos);
  EXPECT_NE(text.find("star.png"), std::string::npos);

  Dataset ds = openVector(path("route.kml"));
  ASSERT_TRUE(ds);
  OGRLayer* route_layer = ds->GetLayerByName("route");
  OGRLayer* points = ds->GetLayerByName("points");
  ASSERT_TRUE(route_layer && points);
  EXPECT_EQ(route_layer->GetFeatureCount() + points->GetFeatureCount(), result.features);
  EXPECT_EQ(points->GetFeatureCount(), 3);
  expectSumsMatchMetrics(pathSums(route_layer), route_.metrics);
  ASSERT_NE(route_layer->GetSpatialRef(), nullptr);
  EXPECT_TRUE(route_layer->GetSpatialRef()->IsGeographic());
}

// hcpp writes the KML itself (GDAL 3.6's LIBKML is quadratic on close), so check what a reader
// gets back: typed fields from the schema, the footprint polygons with their style, and every
// placemark once.
TEST_F(ExportTest, KmlReadsBackWithTypedFieldsAndFootprints) {
  const ExportResult result = run("route.kml", ExportFormat::Kml, /*footprints=*/true);
  const std::string text = readText(path("route.kml"));
  EXPECT_NE(text.find("<Style id=\"footprint\">"), std::string::npos);
  EXPECT_NE(text.find("<color>55bd8231</color>"), std::string::npos);
  EXPECT_NE(text.find("<styleUrl>#footprint</styleUrl>"), std::string::npos);
  std::size_t placemarks = 0;
  for (std::size_t at = text.find("<Placemark "); at != std::string::npos;
       at = text.find("<Placemark ", at + 1)) {
    ++placemarks;
  }
  EXPECT_EQ(placemarks, static_cast<std::size_t>(result.features));

  Dataset ds = openVector(path("route.kml"));
  ASSERT_TRUE(ds);
  OGRLayer* route_layer = ds->GetLayerByName("route");
  OGRLayer* footprints = ds->GetLayerByName("footprints");
  ASSERT_TRUE(route_layer && footprints && ds->GetLayerByName("points"));
  EXPECT_EQ(footprints->GetFeatureCount(), route_.metrics.covered);
  OGRFeatureDefn* defn = route_layer->GetLayerDefn();
  ASSERT_GE(defn->GetFieldIndex("length_m"), 0);
  EXPECT_EQ(defn->GetFieldDefn(defn->GetFieldIndex("length_m"))->GetType(), OFTReal);
  EXPECT_EQ(defn->GetFieldDefn(defn->GetFieldIndex("steps"))->GetType(), OFTInteger);
  EXPECT_EQ(defn->GetFieldDefn(defn->GetFieldIndex("kind"))->GetType(), OFTString);
  expectSumsMatchMetrics(pathSums(route_layer), route_.metrics);
  footprints->ResetReading();
  std::unique_ptr<OGRFeature> first(footprints->GetNextFeature());
  ASSERT_TRUE(first && first->GetGeometryRef());
  EXPECT_EQ(wkbFlatten(first->GetGeometryRef()->getGeometryType()), wkbPolygon);
}

TEST_F(ExportTest, GeoPackageKeepsTheMetricCrsAndLeavesNoSidecars) {
  const ExportResult result = run("route.gpkg", ExportFormat::Gpkg, /*footprints=*/true);
  EXPECT_EQ(filesInDir(), (std::vector<std::string>{"route.footprints.qml", "route.gpkg",
                                                    "route.points.qml", "route.qml"}));
  Dataset ds = openVector(path("route.gpkg"));
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayerCount(), 4);
  // QGIS's default-style table, one row per layer with the style of its geometry type, so every
  // layer opens styled.
  OGRLayer* styles = ds->GetLayerByName("layer_styles");
  ASSERT_TRUE(styles);
  ASSERT_EQ(styles->GetFeatureCount(), 3);
  std::map<std::string, std::string> qml_of;
  for (auto& style : *styles) {
    EXPECT_EQ(style->GetFieldAsInteger("useAsDefault"), 1);
    qml_of[style->GetFieldAsString("f_table_name")] = style->GetFieldAsString("styleQML");
  }
  EXPECT_NE(qml_of["route"].find("categorizedSymbol"), std::string::npos);
  EXPECT_NE(qml_of["route"].find("<layerGeometryType>1<"), std::string::npos);
  EXPECT_NE(qml_of["points"].find("<layerGeometryType>0<"), std::string::npos);
  EXPECT_NE(qml_of["footprints"].find("<layerGeometryType>2<"), std::string::npos);
  EXPECT_EQ(qml_of["points"], readText(path("route.points.qml")));
  OGRLayer* route_layer = ds->GetLayerByName("route");
  OGRLayer* footprints = ds->GetLayerByName("footprints");
  ASSERT_TRUE(route_layer && footprints && ds->GetLayerByName("points"));
  ASSERT_NE(route_layer->GetSpatialRef(), nullptr);
  EXPECT_STREQ(route_layer->GetSpatialRef()->GetAuthorityCode(nullptr), "32651");
  expectSumsMatchMetrics(pathSums(route_layer), route_.metrics);
  EXPECT_EQ(footprints->GetFeatureCount(), route_.metrics.covered);
  double area = 0;
  for (auto& feature : *footprints) area += feature->GetGeometryRef()->toPolygon()->get_Area();
  EXPECT_NEAR(area, route_.metrics.covered * map_.cellAreaM2(), 1e-6);
  EXPECT_EQ(result.features, route_layer->GetFeatureCount() +
                                 ds->GetLayerByName("points")->GetFeatureCount() +
                                 footprints->GetFeatureCount());
  // Metric coordinates: the start point is exactly the start cell's centre.
  OGRLayer* points = ds->GetLayerByName("points");
  points->SetAttributeFilter("role = 'start'");
  std::unique_ptr<OGRFeature> start(points->GetNextFeature());
  ASSERT_TRUE(start);
  const auto* point = start->GetGeometryRef()->toPoint();
  EXPECT_DOUBLE_EQ(point->getX(), map_.geo().cellCenter(map_.start()).x);
  EXPECT_DOUBLE_EQ(point->getY(), map_.geo().cellCenter(map_.start()).y);
}

TEST_F(ExportTest, EveryFormatIsByteForByteDeterministic) {
  const std::vector<std::pair<std::string, ExportFormat>> outputs = {
      {"r.gpkg", ExportFormat::Gpkg},
      {"r.geojson", ExportFormat::GeoJson},
      {"r.kml", ExportFormat::Kml},
      {"r.plan", ExportFormat::Plan},
      {"r.waypoints", ExportFormat::Waypoints}};
  std::vector<std::string> first;
  for (const auto& [name, format] : outputs) {
    run(name, format, /*footprints=*/true);
    first.push_back(readText(path(name)));
  }
  // GeoPackage stamps tables with the time in seconds: let the clock move on.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    run(outputs[i].first, outputs[i].second, /*footprints=*/true);
    EXPECT_EQ(readText(path(outputs[i].first)), first[i]) << outputs[i].first;
  }
}

TEST_F(ExportTest, QgisStyleCategorisesEveryLegStyle) {
  run("route.geojson", ExportFormat::GeoJson);
  const std::string qml = readText(path("route.qml"));
  EXPECT_NE(qml.find("<renderer-v2 type=\"categorizedSymbol\" attr=\"style\""), std::string::npos);
  Dataset ds = openVector(path("route.geojson"));
  ASSERT_TRUE(ds);
  for (auto& feature : *ds->GetLayer(0)) {
    if (std::string(feature->GetFieldAsString("role")) != "path") continue;
    const std::string style = feature->GetFieldAsString("style");
    EXPECT_NE(qml.find("value=\"" + style + "\""), std::string::npos) << style;
  }
  EXPECT_NE(qml.find("255,215,0,255"), std::string::npos);  // outbound yellow
}

TEST_F(ExportTest, SprayedLegsLieInsideTheirCellsAndSwitchOnTheirEdges) {
  const std::vector<grid::Route> routes = {
      route_, testing::walkRoute(map_, testing::twoRechargeWaypoints())};
  const double cell_m = map_.geo().cell_size;
  for (const grid::Route& route : routes) {
    for (bool simplify : {false, true}) {
      const std::vector<RouteLeg> legs = splitRouteIntoLegs(map_, route, 4.0, simplify);
      int spray_legs = 0;
      for (std::size_t i = 0; i < legs.size(); ++i) {
        const RouteLeg& leg = legs[i];
        // A leg's length and times are those of its own polyline, cut at the edges.
        double polyline = 0;
        for (std::size_t v = 1; v < leg.vertices.size(); ++v) {
          polyline += segmentLength(leg.vertices[v - 1], leg.vertices[v]);
        }
        EXPECT_NEAR(polyline * cell_m, leg.length_m, 1e-9);
        EXPECT_NEAR(leg.end_s - leg.start_s, leg.length_m / 4.0, 1e-9);
        if (!leg.spray) continue;
        ++spray_legs;
        const std::set<Cell> cells = sprayedCells(route, leg.first_step, leg.step_count);
        ASSERT_EQ(static_cast<int>(cells.size()), leg.step_count);
        for (std::size_t v = 1; v < leg.vertices.size(); ++v) {
          EXPECT_NEAR(lengthOutside(leg.vertices[v - 1], leg.vertices[v], cells), 0.0, 1e-9)
              << "leg " << i << " sprays outside its cells";
        }
        // On: the edge (or corner) the flight crosses into the first sprayed cell.
        const Cell first = route.steps[leg.first_step].cell;
        const Cell before =
            leg.first_step == 0 ? route.start : route.steps[leg.first_step - 1].cell;
        EXPECT_TRUE(onEdgeOf(leg.vertices.front(), first)) << "leg " << i;
        EXPECT_TRUE(onEdgeOf(leg.vertices.front(), before)) << "leg " << i;
        // Off: the edge the flight crosses out of the last one.
        const int last = leg.first_step + leg.step_count - 1;
        if (last + 1 < static_cast<int>(route.steps.size())) {
          EXPECT_TRUE(onEdgeOf(leg.vertices.back(), route.steps[last].cell)) << "leg " << i;
          EXPECT_TRUE(onEdgeOf(leg.vertices.back(), route.steps[last + 1].cell)) << "leg " << i;
        } else {
          EXPECT_EQ(leg.vertices.back(), centreOf(route.steps[last].cell));
        }
      }
      EXPECT_GE(spray_legs, 2);
      // The sprayed stretches together cover every sprayed cell's full side-to-side crossing:
      // their length is the sum of the cells' crossings (1 or sqrt 2 cells each), except the
      // route's last cell when it is sprayed (flown to its centre only).
      double sprayed = 0, expected = 0;
      for (const RouteLeg& leg : legs) {
        if (leg.spray) sprayed += leg.length_m;
      }
      for (std::size_t s = 0; s < route.steps.size(); ++s) {
        if (route.steps[s].event != grid::StepEvent::Cover) continue;
        const double in = grid::moveLength(route.steps[s].move) / 2;
        const double out =
            s + 1 < route.steps.size() ? grid::moveLength(route.steps[s + 1].move) / 2 : 0.0;
        expected += (in + out) * cell_m;
      }
      EXPECT_NEAR(sprayed, expected, 1e-9);
    }
  }
}

TEST_F(ExportTest, WholeRouteMissionSwitchesTheSprayerOnCellEdges) {
  for (ExportFormat format : {ExportFormat::Plan, ExportFormat::Waypoints}) {
    const std::string name = format == ExportFormat::Plan ? "route.plan" : "route.waypoints";
    const ExportResult result = run(name, format);
    EXPECT_EQ(result.files, std::vector<std::string>{path(name)});
    EXPECT_TRUE(result.sortie_items.empty());
    const MissionRead mission = readMission(map_, path(name), format);
    expectSprayingExactlyOverCells(mission, sprayedCells(route_),
                                   sprayedEnd(route_, route_.metrics.path_length - 1));
  }
}

TEST_F(ExportTest, SortieSummariesSplitTheRouteAtEveryLanding) {
  const grid::Route route = testing::walkRoute(map_, testing::twoRechargeWaypoints());
  ASSERT_EQ(route.metrics.recharges, 2);
  ASSERT_TRUE(route.metrics.complete);
  const std::vector<SortieSummary> sorties = summarizeSorties(route, map_.geo().cell_size);
  ASSERT_EQ(sorties.size(), 3u);
  const Cell station = map_.stations().at(0);
  int moves = 0, sprayed = 0;
  double distance = 0, energy = 0;
  for (std::size_t i = 0; i < sorties.size(); ++i) {
    const SortieSummary& s = sorties[i];
    EXPECT_EQ(s.index, static_cast<int>(i) + 1);
    EXPECT_EQ(s.first_step, i == 0 ? 0 : sorties[i - 1].last_step + 1);
    EXPECT_EQ(s.moves, s.last_step - s.first_step + 1);
    EXPECT_EQ(s.takeoff, i == 0 ? route.start : station);
    EXPECT_EQ(s.sprayed_cells, static_cast<int>(sprayedCells(route, s.first_step, s.moves).size()));
    moves += s.moves;
    sprayed += s.sprayed_cells;
    distance += s.distance_m;
    energy += s.energy;
  }
  EXPECT_EQ(sorties[0].landing, std::optional<Cell>(station));
  EXPECT_EQ(sorties[1].landing, std::optional<Cell>(station));
  EXPECT_EQ(sorties[2].landing, std::nullopt);
  EXPECT_EQ(sorties[2].last_step, static_cast<int>(route.steps.size()) - 1);
  EXPECT_EQ(route.steps[sorties[0].last_step].event, grid::StepEvent::Recharge);
  EXPECT_EQ(moves, route.metrics.path_length);
  EXPECT_EQ(sprayed, route.metrics.covered);
  EXPECT_NEAR(distance, route.metrics.distance_m, 1e-9);
  EXPECT_NEAR(energy, route.metrics.energy_used, 1e-9);
  EXPECT_GT(sorties[1].sprayed_cells, 0);
  EXPECT_GT(sorties[2].sprayed_cells, 0);

  // A route that ends on its landing has no empty sortie after it; no steps, no sortie.
  const grid::Route to_station =
      testing::walkRoute(map_, {{1, 1}, {1, 3}, {2, 3}, {2, 1}, {3, 1}, {3, 5}, {4, 6}, {5, 9}});
  ASSERT_EQ(to_station.steps.back().event, grid::StepEvent::Recharge);
  EXPECT_EQ(summarizeSorties(to_station, 20).size(), 1u);
  EXPECT_TRUE(summarizeSorties(testing::walkRoute(map_, {}), 20).empty());
}

TEST_F(ExportTest, PerSortieMissionsAreCompleteFlightsThatTogetherSprayEveryCell) {
  const grid::Route route = testing::walkRoute(map_, testing::twoRechargeWaypoints());
  const std::vector<SortieSummary> sorties = summarizeSorties(route, map_.geo().cell_size);
  ASSERT_EQ(sorties.size(), 3u);
  for (ExportFormat format : {ExportFormat::Plan, ExportFormat::Waypoints}) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string ext = format == ExportFormat::Plan ? ".plan" : ".waypoints";
    ExportOptions options;
    options.format = format;
    options.per_sortie = true;
    const ExportResult result = exportRoute(map_, route, path("mission" + ext), options);
    const std::vector<std::string> names = {"mission.sortie-01" + ext, "mission.sortie-02" + ext,
                                            "mission.sortie-03" + ext};
    EXPECT_EQ(filesInDir(), names);  // and no whole-route mission.plan
    ASSERT_EQ(result.files.size(), 3u);
    ASSERT_EQ(result.sortie_items.size(), 3u);
    EXPECT_TRUE(result.warnings.empty());
    int total = 0;
    std::set<Cell> sprayed_by_files;
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(result.files[i], path(names[i]));
      const MissionRead mission = readMission(map_, result.files[i], format);
      ASSERT_EQ(static_cast<int>(mission.items.size()), result.sortie_items[i]);
      total += result.sortie_items[i];
      const SortieSummary& sortie = sorties[i];
      // Home and take-off at the sortie's start: the route's start, then the station.
      EXPECT_LT(segmentLength(mission.home, centreOf(sortie.takeoff)), 1e-4) << names[i];
      ASSERT_GE(mission.items.size(), 3u);
      EXPECT_EQ(mission.items.front().command, 22) << names[i];
      EXPECT_LT(segmentLength(mission.items.front().at, centreOf(sortie.takeoff)), 1e-4);
      const MissionItemRead& end = mission.items.back();
      if (sortie.landing) {
        EXPECT_EQ(end.command, 21) << names[i];
        EXPECT_LT(segmentLength(end.at, centreOf(*sortie.landing)), 1e-4);
      } else {
        EXPECT_EQ(end.command, 20) << names[i];  // ends in the field: return to launch
      }
      // One take-off and one landing each: nothing to restart by hand in the middle.
      for (std::size_t k = 1; k + 1 < mission.items.size(); ++k) {
        EXPECT_NE(mission.items[k].command, 21);
        EXPECT_NE(mission.items[k].command, 22);
        EXPECT_NE(mission.items[k].command, 20);
      }
      const std::set<Cell> cells = sprayedCells(route, sortie.first_step, sortie.moves);
      expectSprayingExactlyOverCells(mission, cells, sprayedEnd(route, sortie.last_step));
      sprayed_by_files.insert(cells.begin(), cells.end());
    }
    EXPECT_EQ(total, result.mission_items);
    EXPECT_EQ(sprayed_by_files, sprayedCells(route));
    EXPECT_EQ(static_cast<int>(sprayed_by_files.size()), map_.taskCellCount());
  }
}

// A field boundary in grid coordinates (rows grow south), as WKT in the map's CRS: cols 0.7 to
// 5.3, so the outer halves of the cells in columns 1 and 5 lie outside, with a hole (a pond)
// around the point (1, 2) that the level-1 pass over row 1 crosses.
std::string clipBoundaryWkt(const grid::TaskMap& map) {
  const auto xy = [&](double row, double col) {
    const grid::PointXY p = mapPoint(map.geo(), {row, col});
    return std::to_string(p.x) + " " + std::to_string(p.y);
  };
  const auto ring = [&](double r0, double c0, double r1, double c1) {
    return "(" + xy(r0, c0) + "," + xy(r0, c1) + "," + xy(r1, c1) + "," + xy(r1, c0) + "," +
           xy(r0, c0) + ")";
  };
  return "POLYGON (" + ring(-0.5, 0.7, 9.5, 5.3) + "," + ring(0.8, 1.8, 1.2, 2.2) + ")";
}

// The length (in cells) of segment a-b that lies outside `boundary` (map CRS).
double cellsOutside(const grid::TaskMap& map, const OGRGeometry& boundary, GridPoint a,
                    GridPoint b) {
  OGRLineString line;
  const grid::PointXY pa = mapPoint(map.geo(), a), pb = mapPoint(map.geo(), b);
  line.addPoint(pa.x, pa.y);
  line.addPoint(pb.x, pb.y);
  std::unique_ptr<OGRGeometry> outside(line.Difference(&boundary));
  if (!outside || outside->IsEmpty()) return 0.0;
  const OGRwkbGeometryType type = wkbFlatten(outside->getGeometryType());
  double length = 0;
  if (type == wkbLineString) length = outside->toLineString()->get_Length();
  if (type == wkbMultiLineString) length = outside->toMultiLineString()->get_Length();
  return length / map.geo().cell_size;
}

TEST_F(ExportTest, SprayStopsWhereTheFlightLeavesTheFieldBoundary) {
  const grid::Route route = testing::walkRoute(map_, testing::twoRechargeWaypoints());
  grid::TaskMap bounded = map_;
  bounded.metadata()[kBoundaryMetadataKey] = clipBoundaryWkt(map_);
  OGRGeometry* parsed = nullptr;
  const std::string wkt = clipBoundaryWkt(map_);
  ASSERT_EQ(OGRGeometryFactory::createFromWkt(wkt.c_str(), nullptr, &parsed), OGRERR_NONE);
  const std::unique_ptr<OGRGeometry> boundary(parsed);

  for (bool simplify : {false, true}) {
    const std::vector<RouteLeg> plain = splitRouteIntoLegs(map_, route, 4.0, simplify);
    const std::vector<RouteLeg> clipped = exportLegs(bounded, route, 4.0, simplify, true);
    EXPECT_GT(clipped.size(), plain.size());
    // Without a boundary, or with clipping off, nothing changes.
    EXPECT_EQ(exportLegs(map_, route, 4.0, simplify, true).size(), plain.size());
    EXPECT_EQ(exportLegs(bounded, route, 4.0, simplify, false).size(), plain.size());

    double sprayed_outside = 0, sprayed = 0, plain_inside = 0;
    double length = 0, plain_length = 0, energy = 0, plain_energy = 0;
    int steps = 0, covered = 0, recharges = 0;
    for (std::size_t i = 0; i < clipped.size(); ++i) {
      const RouteLeg& leg = clipped[i];
      length += leg.length_m;
      energy += leg.energy;
      steps += leg.step_count;
      covered += leg.covered;
      recharges += leg.recharges;
      if (i > 0) {
        EXPECT_EQ(leg.vertices.front(), clipped[i - 1].vertices.back()) << "leg " << i;
      }
      if (!leg.spray) continue;
      for (std::size_t v = 1; v < leg.vertices.size(); ++v) {
        sprayed_outside += cellsOutside(map_, *boundary, leg.vertices[v - 1], leg.vertices[v]);
        sprayed += segmentLength(leg.vertices[v - 1], leg.vertices[v]);
      }
    }
    for (const RouteLeg& leg : plain) {
      plain_length += leg.length_m;
      plain_energy += leg.energy;
      if (!leg.spray) continue;
      for (std::size_t v = 1; v < leg.vertices.size(); ++v) {
        plain_inside += segmentLength(leg.vertices[v - 1], leg.vertices[v]) -
                        cellsOutside(map_, *boundary, leg.vertices[v - 1], leg.vertices[v]);
      }
    }
    EXPECT_LT(sprayed_outside, 1e-6);
    // Every stretch the unclipped route sprays inside the boundary is still sprayed (the pond's
    // 0.4-cell crossing and the 0.2-cell rims are what is lost).
    EXPECT_NEAR(sprayed, plain_inside, 1e-6);
    EXPECT_NEAR(length, plain_length, 1e-6);
    EXPECT_NEAR(energy, plain_energy, 1e-6);
    EXPECT_EQ(steps, route.metrics.path_length);
    EXPECT_EQ(covered, route.metrics.covered);
    EXPECT_EQ(recharges, route.metrics.recharges);
  }

  // The missions fly it: the sprayer is off over the pond and outside the rims.
  ExportOptions options;
  options.format = ExportFormat::Plan;
  options.per_sortie = true;
  const ExportResult result = exportRoute(bounded, route, path("mission.plan"), options);
  ASSERT_EQ(result.files.size(), 3u);
  double mission_outside = 0, mission_sprayed = 0;
  for (const std::string& file : result.files) {
    const SprayedPath sprayed = sprayedPath(readMission(bounded, file, ExportFormat::Plan));
    for (const auto& [a, b] : sprayed.segments) {
      mission_outside += cellsOutside(map_, *boundary, a, b);
      mission_sprayed += segmentLength(a, b);
    }
  }
  EXPECT_LT(mission_outside, 1e-4);  // the PROJ round trip of the mission's WGS84 points
  EXPECT_GT(mission_sprayed, 10.0);
}

TEST_F(ExportTest, BoundaryThatIsNotAPolygonIsRefusedByName) {
  grid::TaskMap bounded = map_;
  bounded.metadata()[kBoundaryMetadataKey] = "LINESTRING (0 0, 1 1)";
  ExportOptions options;
  options.format = ExportFormat::Plan;
  try {
    exportRoute(bounded, route_, path("mission.plan"), options);
    FAIL() << "a line boundary was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(kBoundaryMetadataKey), std::string::npos) << e.what();
  }
  EXPECT_TRUE(filesInDir().empty());
}

// An operator flies the files in name order: past 99 sorties the numbers get a digit more.
TEST(SortieMissionPath, NumbersSortInFlyingOrder) {
  EXPECT_EQ(geo::sortieMissionPath("out/m.plan", 1), "out/m.sortie-01.plan");
  EXPECT_EQ(geo::sortieMissionPath("out/m.plan", 7, 12), "out/m.sortie-07.plan");
  EXPECT_EQ(geo::sortieMissionPath("out/m.plan", 7, 243), "out/m.sortie-007.plan");
  EXPECT_EQ(geo::sortieMissionPath("m.waypoints", 243, 243), "m.sortie-243.waypoints");
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "hcpp_sortie_files";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* name : {"m.sortie-01.plan", "m.sortie-100.plan", "m.sortie-x.plan", "m.plan",
                           "n.sortie-01.plan", "m.sortie-02.waypoints"}) {
    std::ofstream((dir / name).string()) << "x";
  }
  EXPECT_EQ(geo::existingSortieMissionFiles((dir / "m.plan").string()),
            (std::vector<std::string>{(dir / "m.sortie-01.plan").string(),
                                      (dir / "m.sortie-100.plan").string()}));
  std::filesystem::remove_all(dir);
}

TEST_F(ExportTest, OneSortieRouteIsWrittenToTheOutputItself) {
  // Ends in the field: returns to launch. Ends on the station: lands there.
  const std::vector<std::pair<std::vector<Cell>, int>> cases = {
      {{{1, 1}, {1, 3}, {2, 3}, {2, 1}}, 20},
      {{{1, 1}, {1, 3}, {2, 3}, {2, 1}, {3, 1}, {3, 5}, {4, 6}, {5, 9}}, 21}};
  for (const auto& [waypoints, last_command] : cases) {
    const grid::Route route = testing::walkRoute(map_, waypoints);
    ExportOptions options;
    options.format = ExportFormat::Plan;
    options.per_sortie = true;
    const ExportResult result = exportRoute(map_, route, path("mission.plan"), options);
    EXPECT_EQ(filesInDir(), std::vector<std::string>{"mission.plan"});
    EXPECT_EQ(result.files, std::vector<std::string>{path("mission.plan")});
    ASSERT_EQ(result.sortie_items.size(), 1u);
    EXPECT_EQ(result.sortie_items[0], result.mission_items);
    const MissionRead mission = readMission(map_, path("mission.plan"), ExportFormat::Plan);
    EXPECT_EQ(static_cast<int>(mission.items.size()), result.mission_items);
    EXPECT_EQ(mission.items.front().command, 22);
    EXPECT_EQ(mission.items.back().command, last_command);
    expectSprayingExactlyOverCells(mission, sprayedCells(route),
                                   sprayedEnd(route, route.metrics.path_length - 1));
  }
}

TEST_F(ExportTest, PerSortieExportIsAllOrNothingAndWarnsPerFile) {
  const grid::Route route = testing::walkRoute(map_, testing::twoRechargeWaypoints());
  ExportOptions options;
  options.format = ExportFormat::Plan;
  options.per_sortie = true;
  // The second file cannot be written: the first, already in place, is taken away again.
  fs::create_directory(path("mission.sortie-02.plan"));
  EXPECT_THROW(exportRoute(map_, route, path("mission.plan"), options), InputError);
  EXPECT_EQ(filesInDir(), std::vector<std::string>{"mission.sortie-02.plan"});
  fs::remove(path("mission.sortie-02.plan"));

  // Asked to stop (Ctrl-C) after two of the three files: those two are taken away again.
  int asked = 0;
  options.should_stop = [&asked] { return ++asked > 2; };
  const ExportResult stopped = exportRoute(map_, route, path("mission.plan"), options);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(asked, 3);
  EXPECT_TRUE(stopped.files.empty());
  EXPECT_TRUE(filesInDir().empty());
  options.should_stop = nullptr;

  options.settings.max_mission_items = 5;
  const ExportResult result = exportRoute(map_, route, path("mission.plan"), options);
  ASSERT_EQ(result.warnings.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(result.warnings[i].rfind(result.files[i] + ": the mission has ", 0), 0u)
        << result.warnings[i];
    EXPECT_NE(result.warnings[i].find("max_mission_items"), std::string::npos);
  }
  // A shorter route exported over them: the earlier sortie files are removed, in one warning.
  options.settings.max_mission_items = 700;
  const ExportResult shorter =
      exportRoute(map_, testing::walkRoute(map_, {{1, 1}, {1, 3}}), path("mission.plan"), options);
  ASSERT_EQ(shorter.warnings.size(), 1u);
  EXPECT_NE(shorter.warnings[0].find("removed 3 mission files of an earlier export"),
            std::string::npos)
      << shorter.warnings[0];
  EXPECT_NE(shorter.warnings[0].find("(mission.sortie-01.plan ... mission.sortie-03.plan)"),
            std::string::npos)
      << shorter.warnings[0];
  EXPECT_EQ(filesInDir(), std::vector<std::string>{"mission.plan"});
  // And the other way: that one-sortie mission.plan goes when a set of sorties replaces it.
  const ExportResult longer = exportRoute(map_, route, path("mission.plan"), options);
  ASSERT_EQ(longer.warnings.size(), 1u);
  EXPECT_NE(longer.warnings[0].find("removed 1 mission file of an earlier export"),
            std::string::npos)
      << longer.warnings[0];
  EXPECT_FALSE(fs::exists(path("mission.plan")));
  for (const std::string& f : longer.files) fs::remove(f);

  // A failure or Ctrl-C over an earlier export leaves that export whole: every file as it was.
  const ExportResult first = exportRoute(map_, route, path("mission.plan"), options);
  ASSERT_EQ(first.files.size(), 3u);
  std::map<std::string, std::string> before;
  for (const std::string& f : first.files) before[f] = readText(f);
  options.settings.altitude_m = 12;  // so that a new set would differ in every file
  asked = 0;
  options.should_stop = [&asked] { return ++asked > 2; };
  EXPECT_TRUE(exportRoute(map_, route, path("mission.plan"), options).interrupted);
  options.should_stop = nullptr;
  fs::remove(first.files[2]);
  fs::create_directory(first.files[2]);
  EXPECT_THROW(exportRoute(map_, route, path("mission.plan"), options), InputError);
  fs::remove(first.files[2]);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(readText(first.files[i]), before[first.files[i]]);
  EXPECT_EQ(filesInDir().size(), 2u);  // no staged file left
}

TEST_F(ExportTest, PointAndFootprintStylesMatchTheirLayers) {
  run("route.geojson", ExportFormat::GeoJson, /*footprints=*/true);
  const std::string lines = readText(path("route.qml"));
  const std::string points = readText(path("route.points.qml"));
  const std::string footprints = readText(path("route.footprints.qml"));
  EXPECT_NE(lines.find("<layerGeometryType>1</layerGeometryType>"), std::string::npos);
  EXPECT_NE(points.find("<layerGeometryType>0</layerGeometryType>"), std::string::npos);
  EXPECT_NE(footprints.find("<layerGeometryType>2</layerGeometryType>"), std::string::npos);
  EXPECT_EQ(points.find("type=\"line\""), std::string::npos);
  EXPECT_NE(points.find("attr=\"role\""), std::string::npos);
  Dataset ds = openVector(path("route.geojson"));
  ASSERT_TRUE(ds);
  int point_features = 0;
  for (auto& feature : *ds->GetLayer(0)) {
    if (feature->GetGeometryRef()->getGeometryType() != wkbPoint) continue;
    ++point_features;
    const std::string role = feature->GetFieldAsString("role");
    EXPECT_NE(points.find("value=\"" + role + "\""), std::string::npos) << role;
  }
  EXPECT_EQ(point_features, 3);
  // Without footprints there is no footprint style.
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  run("route.kml", ExportFormat::Kml);
  EXPECT_EQ(filesInDir(), (std::vector<std::string>{"route.kml", "route.points.qml", "route.qml"}));
}

TEST_F(ExportTest, PlanHasTheFieldsQGroundControlRequires) {
  const ExportResult result = run("route.plan", ExportFormat::Plan);
  const nlohmann::json plan = nlohmann::json::parse(readText(path("route.plan")));
  EXPECT_EQ(plan.at("fileType"), "Plan");
  EXPECT_EQ(plan.at("version"), 1);
  EXPECT_TRUE(plan.at("groundStation").is_string());
  const nlohmann::json& mission = plan.at("mission");
  EXPECT_EQ(mission.at("version"), 2);
  EXPECT_EQ(mission.at("firmwareType"), 3);  // DO_SET_SERVO: MAV_AUTOPILOT_ARDUPILOTMEGA
  for (const char* key : {"firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"}) {
    EXPECT_TRUE(mission.contains(key)) << key;
  }
  const nlohmann::json& items = mission.at("items");
  ASSERT_EQ(static_cast<int>(items.size()), result.mission_items);
  const Wgs84Transform wgs84(map_, "test");
  const LonLat home = wgs84.cellCentre(map_.start());
  EXPECT_NEAR(mission.at("plannedHomePosition").at(0).get<double>(), home.lat, 1e-9);
  EXPECT_NEAR(mission.at("plannedHomePosition").at(1).get<double>(), home.lon, 1e-9);
  EXPECT_EQ(plan.at("rallyPoints").at("points").size(), map_.stations().size());

  std::map<int, int> commands;
  int spray_on = 0, spray_off = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const nlohmann::json& item = items[i];
    EXPECT_EQ(item.at("type"), "SimpleItem");
    EXPECT_EQ(item.at("doJumpId"), static_cast<int>(i) + 1);
    EXPECT_EQ(item.at("autoContinue"), true);
    ASSERT_EQ(item.at("params").size(), 7u);
    const int command = item.at("command");
    commands[command] += 1;
    if (command == 16 || command == 22) {
      EXPECT_EQ(item.at("frame"), 3);
      EXPECT_DOUBLE_EQ(item.at("params").at(6).get<double>(), 3.0);  // default altitude
      EXPECT_NEAR(item.at("params").at(4).get<double>(), 43.35, 0.01);
      EXPECT_NEAR(item.at("params").at(5).get<double>(), 123.0, 0.01);
    }
    if (command == 183) {
      EXPECT_EQ(item.at("params").at(0), 9);
      (item.at("params").at(1) == 1900 ? spray_on : spray_off) += 1;
    }
  }
  EXPECT_EQ(items.at(0).at("command"), 22);  // take off first
  EXPECT_EQ(commands[21], route_.metrics.recharges);
  EXPECT_GE(commands[178], 1);
  EXPECT_GE(spray_on, 2);  // level I, then level II after the recharge
  EXPECT_EQ(spray_on, spray_off);
  for (const auto& [command, count] : commands) {
    EXPECT_TRUE(command == 16 || command == 21 || command == 22 || command == 178 || command == 183)
        << command;
  }
}

TEST_F(ExportTest, SprayerCommandReplacesServoWhenChosen) {
  ExportOptions options;
  options.format = ExportFormat::Plan;
  options.settings.spray_command = "sprayer";
  exportRoute(map_, route_, path("route.plan"), options);
  const nlohmann::json plan = nlohmann::json::parse(readText(path("route.plan")));
  int sprayer = 0;
  for (const auto& item : plan["mission"]["items"]) {
    EXPECT_NE(item["command"], 183);
    sprayer += item["command"] == 216;
  }
  EXPECT_GE(sprayer, 2);
}

// PX4: MAV_CMD_DO_SET_ACTUATOR drives the pump's actuator set, 1 on and -1 off, and leaves the
// other sets unchanged (null in the .plan, which QGC reads as NaN); a .waypoints file cannot say
// "unchanged", so it is refused, as is a set beyond the six the command has.
TEST_F(ExportTest, ActuatorCommandSwitchesOnePx4ActuatorSet) {
  ExportOptions options;
  options.format = ExportFormat::Plan;
  options.settings.spray_command = "actuator";
  options.settings.servo_channel = 2;
  exportRoute(map_, route_, path("route.plan"), options);
  const nlohmann::json plan = nlohmann::json::parse(readText(path("route.plan")));
  EXPECT_EQ(plan["mission"]["firmwareType"], 12);  // MAV_AUTOPILOT_PX4
  int on = 0, off = 0;
  for (const auto& item : plan["mission"]["items"]) {
    EXPECT_NE(item["command"], 183);
    if (item["command"] != 187) continue;
    const nlohmann::json& p = item["params"];
    EXPECT_TRUE(p[0].is_null() && p[2].is_null() && p[5].is_null()) << p.dump();
    EXPECT_EQ(p[6], 0);
    on += p[1] == 1.0;
    off += p[1] == -1.0;
  }
  EXPECT_GE(on, 1);
  EXPECT_EQ(on, off);
  options.format = ExportFormat::Waypoints;
  EXPECT_THROW(exportRoute(map_, route_, path("route.waypoints"), options), InputError);
  options.format = ExportFormat::Plan;
  options.settings.servo_channel = 7;
  EXPECT_THROW(exportRoute(map_, route_, path("route7.plan"), options), InputError);
}

TEST_F(ExportTest, WaypointsFileHasOneWellFormedLinePerItem) {
  const ExportResult result = run("route.waypoints", ExportFormat::Waypoints);
  std::istringstream in(readText(path("route.waypoints")));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "QGC WPL 110");
  int index = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, '\t');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 12u) << line;
    EXPECT_EQ(std::stoi(fields[0]), index);
    EXPECT_EQ(fields[1], index == 0 ? "1" : "0");  // home is the current item
    for (const std::string& f : fields) {
      std::size_t used = 0;
      std::stod(f, &used);
      EXPECT_EQ(used, f.size()) << f;
    }
    EXPECT_EQ(fields[11], "1");
    ++index;
  }
  EXPECT_EQ(index, result.mission_items + 1);  // plus home
}

TEST_F(ExportTest, TooManyMissionItemsIsAWarningNotAnError) {
  ExportOptions options;
  options.format = ExportFormat::Waypoints;
  options.settings.max_mission_items = 5;
  const ExportResult result = exportRoute(map_, route_, path("route.waypoints"), options);
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_NE(result.warnings[0].find("max_mission_items"), std::string::npos);
  EXPECT_TRUE(fs::exists(path("route.waypoints")));
  options.settings.max_mission_items = 700;
  EXPECT_TRUE(exportRoute(map_, route_, path("route.waypoints"), options).warnings.empty());
}

// A wall of obstacles (column 5, rows 2-4) between level 1 and the station; the route goes round
// its top with corners at (1, 8) and (4, 8) that a straight line to the station can skip.
const char* kWallMapText =
    "cell_size 20\n"
    "crs EPSG:32651\n"
    "origin 500000 4800000\n"
    "S.........\n"
    ".11.......\n"
    ".11..#....\n"
    ".....#....\n"
    ".....#...C\n"
    "..........\n";

TEST_F(ExportTest, MissionsFlyTransitsStraightButNeverThroughAnObstacle) {
  const grid::TaskMap map = grid::parseMap(kWallMapText, "wall.map");
  const grid::Route route = testing::walkRoute(
      map, {{1, 1}, {1, 2}, {2, 2}, {2, 1}, {1, 4}, {1, 6}, {1, 8}, {4, 8}, {4, 9}});
  ASSERT_TRUE(route.metrics.complete);
  std::map<bool, MissionRead> missions;
  for (bool straight : {false, true}) {
    ExportOptions options;
    options.format = ExportFormat::Plan;
    options.settings.straight_transits = straight;
    const std::string name = straight ? "straight.plan" : "corners.plan";
    exportRoute(map, route, path(name), options);
    missions[straight] = readMission(map, path(name), ExportFormat::Plan);
    // Spraying is untouched: exactly over the sprayed cells, switched on their edges.
    expectSprayingExactlyOverCells(missions[straight], sprayedCells(route));
  }
  const auto waypoints = [](const MissionRead& m) {
    std::vector<GridPoint> points;
    for (const MissionItemRead& item : m.items) {
      if (item.has_position) points.push_back(item.at);
    }
    return points;
  };
  const std::vector<GridPoint> corners = waypoints(missions[false]);
  const std::vector<GridPoint> straight = waypoints(missions[true]);
  // The sprayer goes off at the corner (1.5, 1.5) as the flight leaves (2, 1). With corners it
  // flies by (1, 2), the edge (1, 2.5) where the repeat over (1, 2) ends, (1, 8) and (4, 8) to the
  // station; straight, by (1, 8) only: the line from (1.5, 1.5) to (4, 8) would cross the wall.
  // Either way the landing flies to the station itself, with no waypoint on it before.
  EXPECT_EQ(straight.size() + 3, corners.size());
  EXPECT_EQ(missions[true].items.size() + 3, missions[false].items.size());
  EXPECT_LT(segmentLength(straight.at(straight.size() - 2), {1, 8}), 1e-4);
  for (const std::vector<GridPoint>* points : {&corners, &straight}) {
    for (std::size_t i = 1; i < points->size(); ++i) {
      EXPECT_GT(segmentLength((*points)[i - 1], (*points)[i]), 1e-4) << "item " << i;
    }
  }
  double corners_m = 0, straight_m = 0;
  for (std::size_t i = 1; i < corners.size(); ++i) corners_m += segmentLength(corners[i - 1], corners[i]);
  for (std::size_t i = 1; i < straight.size(); ++i) {
    straight_m += segmentLength(straight[i - 1], straight[i]);
    // No segment enters an obstacle (the square shrunk by the PROJ round trip's error).
    for (int r = 0; r < map.rows(); ++r) {
      for (int c = 0; c < map.cols(); ++c) {
        if (!map.isObstacle({r, c})) continue;
        EXPECT_FALSE(testing::segmentMeetsCell(straight[i - 1].row, straight[i - 1].col,
                                               straight[i].row, straight[i].col, {r, c}, -1e-4))
            << "segment " << i << " enters obstacle " << r << "," << c;
      }
    }
  }
  EXPECT_LT(straight_m, corners_m - 0.5);
  EXPECT_LT(segmentLength(straight.back(), {4, 9}), 1e-4);
}

// Row 1's pass leaves (1, 2) and the pass down column 9 starts at (1, 9).
const char* kLaneChangeMapText =
    "cell_size 20\n"
    "crs EPSG:32651\n"
    "origin 500000 4800000\n"
    "S...........\n"
    "111......1..\n"
    ".........1..\n"
    ".........1..\n";

TEST_F(ExportTest, MissionsRunAPassOnToItsCellsEdgeInsteadOfChangingLane) {
  const grid::TaskMap map = grid::parseMap(kLaneChangeMapText, "lane.map");
  // East along row 1, off by the corner to row 0 round (1, 3)-(1, 8), back down into (1, 9) by
  // the corner and south: the route turns four times.
  const grid::Route route =
      testing::walkRoute(map, {{1, 0}, {1, 2}, {0, 3}, {0, 8}, {1, 9}, {3, 9}});
  ASSERT_TRUE(route.metrics.complete);
  ExportOptions options;
  options.format = ExportFormat::Plan;
  // Flying every corner moves nothing.
  options.settings.straight_transits = false;
  const ExportResult corners = exportRoute(map, route, path("corners.plan"), options);
  EXPECT_EQ(corners.mission_manoeuvres, 4);
  options.settings.straight_transits = true;
  const ExportResult free = exportRoute(map, route, path("free.plan"), options);
  const MissionRead mission = readMission(map, path("free.plan"), ExportFormat::Plan);
  expectSprayingExactlyOverCells(mission, sprayedCells(route), Cell{3, 9});
  // The pass runs on to (1, 2.5), the stretch flies row 1, the next pass starts on (1, 8.5):
  // the turn south and the one at the start.
  EXPECT_EQ(free.mission_manoeuvres, 2);
  const SprayedPath sprayed = sprayedPath(mission);
  ASSERT_EQ(sprayed.switch_off.size(), 2u);
  EXPECT_LT(segmentLength(sprayed.switch_off[0], {1, 2.5}), 1e-4);
  EXPECT_LT(segmentLength(sprayed.switch_on[1], {1, 8.5}), 1e-4);

  // With the field's boundary recorded, a switch moves only to a point surrounded by task
  // cells; (1, 2.5) and (1, 8.5) touch the cells between the passes, so the switches stay.
  grid::TaskMap bounded = map;
  const auto xy = [&](double row, double col) {
    const grid::PointXY p = mapPoint(map.geo(), {row, col});
    return std::to_string(p.x) + " " + std::to_string(p.y);
  };
  bounded.metadata()[kBoundaryMetadataKey] = "POLYGON ((" + xy(-0.5, -0.5) + "," + xy(-0.5, 11.5) +
                                             "," + xy(3.5, 11.5) + "," + xy(3.5, -0.5) + "," +
                                             xy(-0.5, -0.5) + "))";
  const ExportResult kept = exportRoute(bounded, route, path("bounded.plan"), options);
  const MissionRead bounded_mission = readMission(map, path("bounded.plan"), ExportFormat::Plan);
  expectSprayingExactlyOverCells(bounded_mission, sprayedCells(route), Cell{3, 9});
  const SprayedPath bounded_sprayed = sprayedPath(bounded_mission);
  ASSERT_EQ(bounded_sprayed.switch_off.size(), 2u);
  EXPECT_LT(segmentLength(bounded_sprayed.switch_off[0], {0.5, 2.5}), 1e-4);
  EXPECT_GT(kept.mission_manoeuvres, free.mission_manoeuvres);
}

TEST_F(ExportTest, BadInputsThrowAndWriteNothing) {
  grid::TaskMap no_crs = map_;
  no_crs.geo().crs_wkt.clear();
  no_crs.geo().crs_definition.clear();
  for (ExportFormat format :
       {ExportFormat::GeoJson, ExportFormat::Kml, ExportFormat::Plan, ExportFormat::Waypoints}) {
    ExportOptions options;
    options.format = format;
    EXPECT_THROW(exportRoute(no_crs, route_, path("out"), options), InputError);
  }
  // GeoPackage keeps map coordinates, so it needs no CRS.
  ExportOptions gpkg;
  gpkg.format = ExportFormat::Gpkg;
  EXPECT_NO_THROW(exportRoute(no_crs, route_, path("local.gpkg"), gpkg));
  for (const char* name : {"local.gpkg", "local.qml", "local.points.qml"}) fs::remove(path(name));

  ExportOptions geojson;
  EXPECT_THROW(exportRoute(map_, route_, path("missing/folder/route.geojson"), geojson),
               InputError);
  grid::Route off_map = route_;
  off_map.steps[4].cell = {12, 3};
  EXPECT_THROW(exportRoute(map_, off_map, path("off.geojson"), geojson), InputError);
  geojson.settings.altitude_m = -1;
  EXPECT_THROW(exportRoute(map_, route_, path("low.geojson"), geojson), InputError);
  EXPECT_TRUE(filesInDir().empty());
}

// The settings tree is the export settings' one JSON form and their one set of rules.
TEST_F(ExportTest, SettingsRoundTripAndRejectUnknownKeysByName) {
  ExportSettings settings;
  grid::SettingsRegistry registry;
  registerExportSettings(registry, settings);
  settings.altitude_m = 5.5;
  settings.spray_command = "sprayer";
  const nlohmann::json json = registry.toJson();
  ExportSettings back;
  grid::SettingsRegistry back_registry;
  registerExportSettings(back_registry, back);
  back_registry.applyJson(json, "c.json");
  EXPECT_EQ(back.altitude_m, 5.5);
  EXPECT_EQ(back.spray_command, "sprayer");
  EXPECT_EQ(back.max_mission_items, 700);
  try {
    back_registry.applyJson({{"export", {{"altitude_m", 4}, {"altitud", 3}}}}, "c.json");
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("export.altitud"), std::string::npos) << e.what();
  }
  EXPECT_THROW(back_registry.applyJson({{"export", {{"spray_command", "pump"}}}}, "c.json"),
               InputError);
  EXPECT_THROW(back_registry.applyJson({{"export", {{"speed_m_s", "fast"}}}}, "c.json"),
               InputError);

  // Settings made in code are checked by the same ranges, plus the rule a range cannot say.
  ExportSettings low;
  low.altitude_m = -1;
  try {
    validateExportSettings(low, "export");
    FAIL() << "altitude -1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("export.altitude_m"), std::string::npos) << e.what();
  }
  ExportSettings transit;
  transit.transit_speed_m_s = 0.05;  // within 0..50, but neither 0 nor a speed
  EXPECT_THROW(validateExportSettings(transit, "export"), InputError);
  transit.transit_speed_m_s = 0;
  EXPECT_NO_THROW(validateExportSettings(transit, "export"));
  transit.speed_m_s = std::nan("");
  EXPECT_THROW(validateExportSettings(transit, "export"), InputError);
}

TEST_F(ExportTest, SettingsJoinTheProjectSettingsTree) {
  ExportSettings settings;
  grid::SettingsRegistry registry;
  registerExportSettings(registry, settings);
  registry.applyOverride("export.altitude_m=5", "--set");
  registry.applyJson({{"export", {{"spray_command", "sprayer"}}}}, "config.json");
  EXPECT_EQ(settings.altitude_m, 5.0);
  EXPECT_EQ(settings.spray_command, "sprayer");
  EXPECT_THROW(registry.applyOverride("export.altitude_m=0", "--set"), InputError);
  EXPECT_EQ(registry.toJson().at("export").at("altitude_m"), 5.0);
  EXPECT_EQ(registry.toJson().at("export").at("spray_command"), "sprayer");
}

TEST_F(ExportTest, FormatComesFromTheExtensionOrTheOption) {
  EXPECT_EQ(exportFormatFromPath("a/route.GeoJSON"), ExportFormat::GeoJson);
  EXPECT_EQ(exportFormatFromPath("route.kml"), ExportFormat::Kml);
  EXPECT_EQ(exportFormatFromPath("route.gpkg"), ExportFormat::Gpkg);
  EXPECT_EQ(exportFormatFromPath("route.plan"), ExportFormat::Plan);
  EXPECT_EQ(exportFormatFromPath("route.waypoints"), ExportFormat::Waypoints);
  EXPECT_THROW(exportFormatFromPath("route.shp"), InputError);
  EXPECT_EQ(parseExportFormat("plan", "--format"), ExportFormat::Plan);
  EXPECT_THROW(parseExportFormat("shp", "--format"), InputError);
}

}  // namespace
}  // namespace hcpp::geo
