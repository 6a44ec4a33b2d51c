#include "geo/export.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "geo/export_crs.h"
#include "geo/export_legs.h"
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
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("hcpp_export_") + info->name());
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
        EXPECT_TRUE(map_.isStation(leg.vertices.back()));
        EXPECT_EQ(leg.kind, LegKind::ToStation);
        EXPECT_EQ(leg.segment, 0);
        EXPECT_GT(leg.step_count, 1);
      }
      if (i > 0) {
        EXPECT_EQ(leg.vertices.front(), legs[i - 1].vertices.back());
        EXPECT_DOUBLE_EQ(leg.start_s, legs[i - 1].end_s);
      }
      EXPECT_EQ(leg.spray, leg.covered == leg.step_count);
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
  EXPECT_EQ(filesInDir(), (std::vector<std::string>{"route.geojson", "route.qml"}));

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

  // Read back, the path vertices project onto the cell centres within 1 cm.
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
      const grid::PointXY centre = map_.geo().cellCenter(leg.vertices[i]);
      EXPECT_LT(std::hypot(x - centre.x, y - centre.y), 0.01);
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

TEST_F(ExportTest, GeoPackageKeepsTheMetricCrsAndLeavesNoSidecars) {
  const ExportResult result = run("route.gpkg", ExportFormat::Gpkg, /*footprints=*/true);
  EXPECT_EQ(filesInDir(), (std::vector<std::string>{"route.gpkg", "route.qml"}));
  Dataset ds = openVector(path("route.gpkg"));
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayerCount(), 4);
  // QGIS's default-style table, so the route opens in the paper's colours.
  OGRLayer* styles = ds->GetLayerByName("layer_styles");
  ASSERT_TRUE(styles);
  ASSERT_EQ(styles->GetFeatureCount(), 1);
  std::unique_ptr<OGRFeature> style(styles->GetNextFeature());
  EXPECT_STREQ(style->GetFieldAsString("f_table_name"), "route");
  EXPECT_EQ(style->GetFieldAsInteger("useAsDefault"), 1);
  EXPECT_NE(std::string(style->GetFieldAsString("styleQML")).find("categorizedSymbol"),
            std::string::npos);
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

TEST_F(ExportTest, PlanHasTheFieldsQGroundControlRequires) {
  const ExportResult result = run("route.plan", ExportFormat::Plan);
  const nlohmann::json plan = nlohmann::json::parse(readText(path("route.plan")));
  EXPECT_EQ(plan.at("fileType"), "Plan");
  EXPECT_EQ(plan.at("version"), 1);
  EXPECT_TRUE(plan.at("groundStation").is_string());
  const nlohmann::json& mission = plan.at("mission");
  EXPECT_EQ(mission.at("version"), 2);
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
  fs::remove(path("local.gpkg"));
  fs::remove(path("local.qml"));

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

TEST_F(ExportTest, SettingsRoundTripAndRejectUnknownKeysByName) {
  ExportSettings settings;
  settings.altitude_m = 5.5;
  settings.spray_command = "sprayer";
  const nlohmann::json json = settings;
  const ExportSettings back = json.get<ExportSettings>();
  EXPECT_EQ(back.altitude_m, 5.5);
  EXPECT_EQ(back.spray_command, "sprayer");
  EXPECT_EQ(back.max_mission_items, 700);
  try {
    nlohmann::json({{"altitude_m", 4}, {"altitud", 3}}).get<ExportSettings>();
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("export.altitud"), std::string::npos) << e.what();
  }
  EXPECT_THROW(nlohmann::json({{"spray_command", "pump"}}).get<ExportSettings>(), InputError);
  EXPECT_THROW(nlohmann::json({{"speed_m_s", "fast"}}).get<ExportSettings>(), InputError);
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
  EXPECT_EQ(registry.toJson().at("export"), nlohmann::json(settings));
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
