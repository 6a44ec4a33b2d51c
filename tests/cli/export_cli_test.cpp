// `hcpp export` run as a user would: files appear beside each other, bad inputs (and routes that
// do not replay on their map) fail with exit 2, incomplete routes with exit 3, one line on stderr,
// and nothing written.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../geo/route_test_util.h"
#include "cli/route_check.h"
#include "cli_test_util.h"
#include "geo/export.h"
#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// A field too large for one tank or battery: the planner recharges on the station, so the route
// has several sorties. Obstacles beside the task cells give a hand-edited route somewhere to
// crash.
std::string bigFieldMapText() {
  std::string text = "cell_size 20\ncrs EPSG:32651\norigin 500000 4800000\n";
  for (int r = 0; r < 12; ++r) {
    std::string row(24, '.');
    for (int c = 1; r >= 1 && r <= 8 && c <= 20; ++c) row[c] = c <= 10 ? '1' : '2';
    if (r == 0) row[0] = 'S';
    if (r == 4 || r == 5) row[21] = '#';
    if (r == 10) row[22] = 'C';
    text += row + "\n";
  }
  return text;
}

class ExportCli : public TempDirTest {
 protected:
  // Routes come from the planner, so they replay exactly as `hcpp export` checks them; for a
  // UAV whose swath is the maps' 20 m cells, so that missions may be written.
  void SetUp() override {
    TempDirTest::SetUp();
    map_path_ = write("field.map", kFieldMapText);
    route_ = plan("field.map", "route.json");
  }
  grid::Route plan(const std::string& map, const std::string& route,
                   const std::string& extra = "") {
    const CommandResult result = runHcppBinary("plan " + path(map) + " --algo tsp -o " +
                                               path(route) + " --set uav.swath_m=20 " + extra);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return grid::readRouteFile(path(route));
  }
  void expectFailure(const std::string& args, const std::string& message_part, int exit_code = 2) {
    const std::vector<std::string> before = files();
    const CommandResult result = runHcppBinary(args);
    EXPECT_EQ(result.exit_code, exit_code) << args << "\n" << result.err;
    EXPECT_EQ(lineCount(result.err), 1) << result.err;
    EXPECT_NE(result.err.find(message_part), std::string::npos) << result.err;
    EXPECT_EQ(files(), before) << "something was written for: " << args;
  }
  std::string map_path_;
  grid::Route route_;
};

TEST_F(ExportCli, WritesEveryFormatFromTheExtension) {
  for (const std::string name : {"r.geojson", "r.kml", "r.gpkg", "r.plan", "r.waypoints"}) {
    const CommandResult result =
        runHcppBinary("export " + path("route.json") + " -o " + path(name));
    ASSERT_EQ(result.exit_code, 0) << name << ": " << result.err;
    EXPECT_TRUE(fs::exists(path(name))) << name;
    EXPECT_TRUE(result.err.empty()) << result.err;
  }
  EXPECT_TRUE(fs::exists(path("r.qml")));
  EXPECT_TRUE(fs::exists(path("r.points.qml")));
  const nlohmann::json plan = nlohmann::json::parse(readAll(path("r.plan")));
  EXPECT_EQ(plan["fileType"], "Plan");
}

TEST_F(ExportCli, AltitudeSpeedAndFormatOptionsReachTheFile) {
  // --speed is for routes in the paper's units; a physical route flies its planned speeds.
  plan("field.map", "paper.json", "--preset paper");
  const CommandResult result =
      runHcppBinary("export " + path("paper.json") + " -o " + path("mission.txt") +
                    " --format plan --altitude 6.5 --speed 3 --spray-command sprayer");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json plan = nlohmann::json::parse(readAll(path("mission.txt")));
  EXPECT_EQ(plan["mission"]["cruiseSpeed"], 3.0);
  EXPECT_EQ(plan["mission"]["items"][0]["params"][6], 6.5);
  bool sprayer = false;
  for (const auto& item : plan["mission"]["items"]) sprayer = sprayer || item["command"] == 216;
  EXPECT_TRUE(sprayer);
}

// A physical route's missions fly the speeds it was planned with: the dose and the battery
// depend on them, so another speed is refused (the planned one is accepted), by export and run.
TEST_F(ExportCli, APhysicalRoutesSpeedsCannotBeChangedAtExport) {
  for (const std::string& option :
       {std::string("--speed 15"), std::string("--set export.transit_speed_m_s=25"),
        // the setting's own default, given on purpose, is a speed asked for too
        std::string("--speed 4")}) {
    expectFailure("export " + path("route.json") + " -o " + path("m.plan") + " " + option,
                  "a physical route's missions fly the speeds it was planned with", 1);
  }
  // The refusal names the option that was given.
  const CommandResult transit =
      runHcppBinary("export " + path("route.json") + " -o " + path("m.plan") +
                    " --set export.transit_speed_m_s=25");
  EXPECT_EQ(transit.err.find("--speed"), std::string::npos) << transit.err;
  const CommandResult same =
      runHcppBinary("export " + path("route.json") + " -o " + path("m.plan") + " --speed 7");
  EXPECT_EQ(same.exit_code, 0) << same.err;
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  expectFailure("run " + data + "changchun_ccc.tif --aoi " + data +
                    "parcel_boundary.geojson --set export.speed_m_s=12 -o " + path("job"),
                "re-plan with --set uav.spray_speed_m_s=12", 1);
}

// An altitude no spray job flies at is written as asked, with a warning; the default is quiet.
TEST_F(ExportCli, AnAltitudeNoSprayJobFliesAtIsWarned) {
  const CommandResult high =
      runHcppBinary("export " + path("route.json") + " -o " + path("h.plan") + " --altitude 80");
  ASSERT_EQ(high.exit_code, 0) << high.err;
  EXPECT_NE(high.err.find("warning: export.altitude_m 80 m: the spray would drift off the swath"),
            std::string::npos)
      << high.err;
  const CommandResult normal =
      runHcppBinary("export " + path("route.json") + " -o " + path("n.plan"));
  ASSERT_EQ(normal.exit_code, 0) << normal.err;
  EXPECT_EQ(normal.err.find("altitude"), std::string::npos) << normal.err;
}

TEST_F(ExportCli, TooManyItemsWarnsOnStderrAndStillWrites) {
  const CommandResult result = runHcppBinary("export " + path("route.json") + " -o " +
                                             path("r.waypoints") + " --max-items 4");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.err.find("warning"), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(path("r.waypoints")));
}

// A --set outside export.* cannot change a planned route: refused, so that no one flies missions
// believed re-cut for another battery.
TEST_F(ExportCli, APlanningSettingIsRefused) {
  expectFailure("export " + path("route.json") + " -o " + path("r.plan") +
                    " --set uav.battery_wh=500 export.altitude_m=4",
                "--set: uav.battery_wh=500: export draws and writes the route as it was planned",
                1);
}

TEST_F(ExportCli, MissingOrChangedMapIsRefused) {
  fs::rename(map_path_, path("moved.map"));
  expectFailure("export " + path("route.json") + " -o " + path("r.geojson"), "not found");
  fs::rename(path("moved.map"), map_path_);
  write("field.map", std::string(kFieldMapText) + "..........\n");  // one more row
  expectFailure("export " + path("route.json") + " -o " + path("r.geojson"),
                "is not the one the route was planned on");
  write("other.map", "S.1\n...\n");
  expectFailure(
      "export " + path("route.json") + " --map " + path("other.map") + " -o " + path("r.geojson"),
      "is not the one the route was planned on");
}

// A folder of a map and its route copied to the field laptop exports there: the route names its
// map relative to its own folder (solve's mapPathSeenFromRoute), or, as here, by an absolute
// path that no longer exists, and the map is then found by its file name next to the route.
TEST_F(ExportCli, AFolderOfMapAndRouteExportsWhereverItIsCopied) {
  fs::create_directory(path("copy"));
  fs::copy_file(map_path_, path("copy/field.map"));
  fs::copy_file(path("route.json"), path("copy/route.json"));
  fs::remove(map_path_);  // only the copy is left
  const CommandResult result =
      runHcppBinary("export " + path("copy/route.json") + " -o " + path("copy/r.geojson"));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(fs::exists(path("copy/r.geojson")));
}

TEST_F(ExportCli, RouteOfOneSortieIsExactlyTheOutputFile) {
  ASSERT_EQ(route_.metrics.recharges, 0);
  const CommandResult result =
      runHcppBinary("export " + path("route.json") + " -o " + path("mission.plan"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(files(), (std::vector<std::string>{"field.map", "mission.plan", "route.json"}));
  const nlohmann::json items =
      nlohmann::json::parse(readAll(path("mission.plan")))["mission"]["items"];
  EXPECT_EQ(items.front()["command"], 22);
  EXPECT_EQ(items.back()["command"], 21);  // a physical route ends with the landing at home
  EXPECT_EQ(result.out.substr(0, result.out.find('\n') + 1),
            path("mission.plan") + ": plan, " + std::to_string(items.size()) + " mission items\n");
}

TEST_F(ExportCli, RouteWithRechargesBecomesOneMissionPerSortie) {
  write("big.map", bigFieldMapText());
  const grid::Route route = plan("big.map", "big.json");
  ASSERT_GE(route.metrics.recharges, 2);
  const int sorties =
      route.metrics.recharges + (route.steps.back().event == grid::StepEvent::Recharge ? 0 : 1);
  for (const std::string ext : {".plan", ".waypoints"}) {
    const CommandResult result =
        runHcppBinary("export " + path("big.json") + " -o " + path("mission" + ext));
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_FALSE(fs::exists(path("mission" + ext)));  // no whole-route mission beside them
    std::istringstream out(result.out);
    std::string line;
    for (int i = 1; i <= sorties; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "mission.sortie-%02d", i);
      const std::string file = path(name + ext);
      ASSERT_TRUE(fs::exists(file)) << file;
      int items = 0;
      int first = 0, last = 0;
      if (ext == ".plan") {
        const nlohmann::json plan = nlohmann::json::parse(readAll(file));
        const nlohmann::json& list = plan["mission"]["items"];
        items = static_cast<int>(list.size());
        first = list.front()["command"];
        last = list.back()["command"];
      } else {
        std::istringstream text(readAll(file));
        std::vector<std::string> lines;
        for (std::string l; std::getline(text, l);) lines.push_back(l);
        items = static_cast<int>(lines.size()) - 2;  // header and home
        const auto command = [](const std::string& l) {
          std::stringstream split(l);
          std::string field;
          for (int f = 0; f < 4; ++f) std::getline(split, field, '\t');
          return std::stoi(field);
        };
        first = command(lines.at(2));
        last = command(lines.back());
      }
      EXPECT_EQ(first, 22) << file;
      // Every sortie lands: at a recharge, and the last one home at the end of the route.
      EXPECT_EQ(last, 21) << file;
      ASSERT_TRUE(std::getline(out, line));
      EXPECT_EQ(line, file + ": " + ext.substr(1) + ", sortie " + std::to_string(i) + " of " +
                          std::to_string(sorties) + ", " + std::to_string(items) +
                          " mission items");
    }
    ASSERT_TRUE(std::getline(out, line));
    EXPECT_EQ(line.rfind("turns flown: ", 0), 0u) << line;
    ASSERT_TRUE(std::getline(out, line));
    EXPECT_EQ(line.rfind("spray footprint of the missions: ", 0), 0u) << line;
    EXPECT_FALSE(std::getline(out, line)) << line;
  }
}

// The turns the missions fly, counted as the route's are: with every corner of the route flown,
// exactly the route's count and angle; with straight transits no more turns.
TEST_F(ExportCli, MissionsCountTheTurnsTheyFly) {
  write("big.map", bigFieldMapText());
  const grid::Route route = plan("big.map", "big.json");
  ASSERT_GE(route.metrics.recharges, 2);
  const auto turnsLine = [&](const std::string& set) {
    const CommandResult result =
        runHcppBinary("export " + path("big.json") + " -o " + path("m.plan") + set);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    const std::size_t at = result.out.find("turns flown: ");
    EXPECT_NE(at, std::string::npos) << result.out;
    return at == std::string::npos ? std::string()
                                   : result.out.substr(at, result.out.find('\n', at) + 1 - at);
  };
  const std::string route_part = std::to_string(route.metrics.manoeuvres) + ", " +
                                 std::to_string(std::lround(route.metrics.turn_angle_deg));
  EXPECT_EQ(turnsLine(" --set export.straight_transits=false"),
            "turns flown: " + route_part + " degrees in all (the route: " + route_part +
                "; a U-turn counts once)\n");
  // Flown straight where it does not add a turn: never more turns than the route's.
  const std::string straight = turnsLine("");
  EXPECT_NE(straight.find("(the route: " + route_part + ";"), std::string::npos);
  EXPECT_LE(std::stoi(straight.substr(13)), route.metrics.manoeuvres) << straight;
}

TEST_F(ExportCli, RouteThroughAnObstacleIsRefused) {
  // Cut the planned route where it passes an obstacle and fly into it instead, the way a route
  // edited by hand would: the steps still chain, so only the replay can tell.
  write("big.map", bigFieldMapText());
  const grid::TaskMap map = grid::readMapFile(path("big.map"));
  grid::Route route = plan("big.map", "big.json");
  bool edited = false;
  for (std::size_t i = 0; i < route.steps.size() && !edited; ++i) {
    const grid::Cell from = i == 0 ? route.start : route.steps[i - 1].cell;
    for (int m = 0; m < 8 && !edited; ++m) {
      const grid::Move move = static_cast<grid::Move>(m);
      const grid::Cell into = grid::step(from, move);
      if (!map.inBounds(into) || !map.isObstacle(into)) continue;
      route.steps.resize(i + 1);
      route.steps[i].move = move;
      route.steps[i].cell = into;
      route.steps[i].event = grid::StepEvent::Transit;
      route.steps[i].level = 0;
      edited = true;
    }
  }
  ASSERT_TRUE(edited);
  grid::writeRouteFile(path("crash.json"), route);
  expectFailure("export " + path("crash.json") + " -o " + path("crash.plan"), "enters an obstacle");
  expectFailure("export " + path("crash.json") + " -o " + path("crash.geojson"), "crash.json");
}

TEST_F(ExportCli, RouteOnANegativeBatteryIsRefused) {
  // A route file whose battery runs out halfway: the steps still chain and the map matches.
  grid::Route route = route_;
  for (std::size_t i = route.steps.size() / 2; i < route.steps.size(); ++i) {
    route.steps[i].battery = -1.0 - static_cast<double>(i);
  }
  grid::writeRouteFile(path("empty.json"), route);
  expectFailure("export " + path("empty.json") + " -o " + path("empty.plan"),
                "step " + std::to_string(route.steps.size() / 2) + ": reported battery");
}

TEST_F(ExportCli, RouteWithLyingEventsIsRefused) {
  grid::Route route = route_;
  for (grid::RouteStep& step : route.steps) {
    if (step.event == grid::StepEvent::Transit) {
      step.event = grid::StepEvent::Cover;  // claims to spray a non-task cell
      break;
    }
  }
  grid::writeRouteFile(path("lie.json"), route);
  expectFailure("export " + path("lie.json") + " -o " + path("lie.waypoints"), "priority rule");
}

// The drawings time each leg as the planner flew it (the spraying and transit speeds, turns
// included), so the last leg ends at the route's flight time and a transit leg takes its length
// at the transit speed.
TEST_F(ExportCli, LegTimesEndAtTheRoutesFlightTime) {
  write("big.map", bigFieldMapText());
  const grid::Route route = plan("big.map", "big.json");
  ASSERT_GT(route.metrics.sorties, 1);
  for (const std::string name : {"big.geojson", "big.kml"}) {
    const CommandResult r = runHcppBinary("export " + path("big.json") + " -o " + path(name));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const nlohmann::json drawn = nlohmann::json::parse(readAll(path("big.geojson")));
  double last_end = 0;
  for (const nlohmann::json& f : drawn["features"]) {
    const nlohmann::json& p = f["properties"];
    if (!p.contains("end_s")) continue;
    last_end = std::max(last_end, p["end_s"].get<double>());
    EXPECT_LE(p["start_s"].get<double>(), p["end_s"].get<double>() + 1e-9);
  }
  EXPECT_NEAR(last_end, route.metrics.flight_time_s, 1e-6 * route.metrics.flight_time_s);
  EXPECT_NE(readAll(path("big.kml")).find("end_s"), std::string::npos);
}

// A drawing named like the task map would overwrite the raster's QGIS style: refused.
TEST_F(ExportCli, ARastersStyleIsNotReplacedByARouteStyle) {
  const std::string style = "<qgis><pipe><rasterrenderer type=\"paletted\"/></pipe></qgis>\n";
  write("taskmap.qml", style);
  const CommandResult r =
      runHcppBinary("export " + path("route.json") + " -o " + path("taskmap.geojson"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("taskmap.qml is a raster's QGIS style"), std::string::npos) << r.err;
  EXPECT_EQ(readAll(path("taskmap.qml")), style);
  EXPECT_FALSE(fs::exists(path("taskmap.geojson")));
}

// Passes one cell apart on 20 m cells with the default 11 m swath leave 45 % of every cell
// unsprayed: no mission is written for that UAV (the drawings still are), and the message says
// what to change.
TEST_F(ExportCli, NoMissionWhereTheCellsAreNotTheSwathsWidth) {
  const CommandResult planned =
      runHcppBinary("plan " + map_path_ + " --algo tsp -o " + path("narrow_swath.json"));
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  EXPECT_NE(planned.err.find("leave 45 % of each cell unsprayed"), std::string::npos)
      << planned.err;
  const CommandResult mission =
      runHcppBinary("export " + path("narrow_swath.json") + " -o " + path("m.plan"));
  EXPECT_EQ(mission.exit_code, 2) << mission.err;
  EXPECT_EQ(lineCount(mission.err), 1) << mission.err;
  EXPECT_NE(mission.err.find("narrow_swath.json: cells of 20 m are wider than the 11 m swath"),
            std::string::npos)
      << mission.err;
  EXPECT_NE(mission.err.find("set uav.swath_m"), std::string::npos) << mission.err;
  EXPECT_TRUE(geo::existingSortieMissionFiles(path("m.plan")).empty());
  EXPECT_FALSE(fs::exists(path("m.plan")));
  const CommandResult drawing =
      runHcppBinary("export " + path("narrow_swath.json") + " -o " + path("m.geojson"));
  EXPECT_EQ(drawing.exit_code, 0) << drawing.err;
}

TEST_F(ExportCli, IncompleteRouteNeedsAllowIncomplete) {
  const grid::Route route = plan("field.map", "short.json", "--set env.t_max=8 --allow-incomplete");
  ASSERT_NE(route.status, grid::RouteStatus::Complete);
  expectFailure("export " + path("short.json") + " -o " + path("short.plan"),
                "the route is incomplete", 3);
  expectFailure("export " + path("short.json") + " -o " + path("short.geojson"),
                "--allow-incomplete", 3);
  const CommandResult allowed = runHcppBinary("export " + path("short.json") + " -o " +
                                              path("short.plan") + " --allow-incomplete");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  EXPECT_TRUE(fs::exists(path("short.plan")));
}

TEST_F(ExportCli, RouteThatDoesNotFitItsMapIsRefused) {
  grid::Route broken = route_;
  broken.steps[2].cell = {30, 30};
  grid::writeRouteFile(path("broken.json"), broken);
  expectFailure("export " + path("broken.json") + " -o " + path("r.kml"), "outside");
}

TEST_F(ExportCli, UnknownFormatAndUnwritableOutputAreRefused) {
  expectFailure("export " + path("route.json") + " -o " + path("r.shp"), "--format", 1);
  const CommandResult shp =
      runHcppBinary("export " + path("route.json") + " -o " + path("r.geojson") + " --format shp");
  EXPECT_EQ(shp.exit_code, 1) << shp.err;  // a usage error: no input makes shp a format
  EXPECT_NE(shp.err.find("--format"), std::string::npos) << shp.err;
  EXPECT_FALSE(fs::exists(path("r.geojson")));
  expectFailure("export " + path("route.json") + " -o " + path("no/such/dir/r.geojson"),
                "does not exist");
  const std::string route_text = readAll(path("route.json"));
  expectFailure("export " + path("route.json") + " -o " + path("route.json") + " --format geojson",
                "is also an input");
  EXPECT_EQ(readAll(path("route.json")), route_text);
  // Out of range is a usage error (exit 1), by its flag as by --set.
  expectFailure("export " + path("route.json") + " -o " + path("r.plan") + " --altitude -3",
                "--altitude: setting 'export.altitude_m' is -3", 1);
  expectFailure(
      "export " + path("route.json") + " -o " + path("r.plan") + " --set export.altitude_m=-3",
      "altitude_m", 1);
}

}  // namespace
}  // namespace hcpp::testing

namespace hcpp::testing {
namespace {

// The sample raster is in EPSG:4326; `hcpp taskmap` warps it into a UTM grid. Exported back to
// WGS84, every sprayed cell must sit on the sample field, inside its boundary polygons.
TEST_F(ExportCli, RouteFromTheGeographicSampleRasterLandsOnTheField) {
  const std::string samples = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const CommandResult taskmap = runHcppBinary(
      "taskmap " + samples + "changchun_ccc.tif -o " + path("field.tif") + " --aoi " + samples +
      "field_boundary.geojson --stations " + samples + "stations.geojson --cell-size 40");
  ASSERT_EQ(taskmap.exit_code, 0) << taskmap.err;
  const CommandResult plan = runHcppBinary("plan " + path("field.tif") + " --algo tsp -o " +
                                           path("field_route.json") + " --set uav.swath_m=40");
  ASSERT_NE(plan.exit_code, 1) << plan.err;  // incomplete routes (battery) are fine here
  ASSERT_TRUE(fs::exists(path("field_route.json"))) << plan.err;
  const CommandResult exported =
      runHcppBinary("export " + path("field_route.json") + " -o " + path("field_route.geojson") +
                    " --footprints --allow-incomplete");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;

  GDALAllRegister();
  auto open = [](const std::string& file) {
    return GDALDataset::FromHandle(
        GDALOpenEx(file.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
  };
  GDALDataset* boundary = open(samples + "field_boundary.geojson");
  GDALDataset* route = open(path("field_route.geojson"));
  ASSERT_TRUE(boundary && route);
  std::vector<std::unique_ptr<OGRGeometry>> fields;
  for (auto& feature : *boundary->GetLayer(0)) {
    fields.emplace_back(feature->GetGeometryRef()->clone());
  }
  int inside = 0, outside = 0;
  for (auto& feature : *route->GetLayer(0)) {
    if (std::string(feature->GetFieldAsString("role")) != "footprint") continue;
    OGRPoint centre;
    ASSERT_EQ(feature->GetGeometryRef()->Centroid(&centre), OGRERR_NONE);
    bool on_field = false;
    for (const auto& field : fields) on_field = on_field || field->Contains(&centre);
    (on_field ? inside : outside) += 1;
  }
  GDALClose(boundary);
  GDALClose(route);
  EXPECT_GT(inside, 50);
  EXPECT_EQ(outside, 0);
}

// A station's cell centre is metres from where the user put the station (up to 28 m at 40 m
// cells): every mission takes off from and lands on the point given, flying over the cell's
// centre on the way, and the rally points and the route's station point are there too.
TEST_F(ExportCli, MissionsTakeOffAndLandOnTheStationGiven) {
  const std::string samples = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const double lat = 43.80992, lon = 125.382125;  // sample_data/stations.geojson's station A
  const CommandResult taskmap = runHcppBinary(
      "taskmap " + samples + "changchun_ccc.tif -o " + path("field.tif") + " --aoi " + samples +
      "field_boundary.geojson --station 125.382125,43.80992 --cell-size 40");
  ASSERT_EQ(taskmap.exit_code, 0) << taskmap.err;
  // info says where it was given, for the operator to check, not the raw CRS pair.
  const CommandResult info = runHcppBinary("info " + path("field.tif"));
  EXPECT_NE(info.out.find("\n  given at    43.809920, 125.382125 (row "), std::string::npos)
      << info.out;
  EXPECT_EQ(info.out.find("  pads: "), std::string::npos) << info.out;
  const CommandResult planned =
      runHcppBinary("plan " + path("field.tif") + " --algo swath -o " + path("route.json") +
                    " --set uav.swath_m=40 --allow-incomplete");
  ASSERT_EQ(planned.exit_code, 0) << planned.err;  // one station leaves the far cells out
  const CommandResult exported = runHcppBinary("export " + path("route.json") + " -o " +
                                               path("m.plan") + " --allow-incomplete");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.out.find("\nspray footprint of the missions: "), std::string::npos)
      << exported.out;
  const CommandResult drawn = runHcppBinary("export " + path("route.json") + " -o " +
                                            path("m.geojson") + " --allow-incomplete");
  ASSERT_EQ(drawn.exit_code, 0) << drawn.err;

  // Metres between two WGS84 points this close (an equirectangular approximation).
  const auto metres = [](double lat_a, double lon_a, double lat_b, double lon_b) {
    const double k = 111320.0;
    return std::hypot((lat_a - lat_b) * k, (lon_a - lon_b) * k * std::cos(lat_a * M_PI / 180));
  };
  std::vector<std::string> plans;
  for (const std::string& name : files()) {
    if (name.rfind("m.", 0) == 0 && fs::path(name).extension() == ".plan") {
      plans.push_back(path(name));
    }
  }
  ASSERT_FALSE(plans.empty()) << exported.out;
  int landings = 0;
  for (const std::string& file : plans) {
    const nlohmann::json plan = nlohmann::json::parse(readAll(file));
    const nlohmann::json& items = plan["mission"]["items"];
    const auto at = [&](std::size_t i) {
      return std::pair<double, double>{items[i]["params"][4], items[i]["params"][5]};
    };
    ASSERT_EQ(items.front()["command"], 22) << file;
    EXPECT_LT(metres(at(0).first, at(0).second, lat, lon), 0.01) << file;
    // Then the speed, then the cell's centre: off the pad, but inside the 40 m cell.
    ASSERT_EQ(items[2]["command"], 16) << file;
    const double off = metres(at(2).first, at(2).second, lat, lon);
    EXPECT_GT(off, 0.5) << file;
    EXPECT_LT(off, 40 / std::sqrt(2.0) + 0.5) << file;
    for (std::size_t i = 1; i < items.size(); ++i) {
      if (items[i]["command"] != 21) continue;
      ++landings;
      EXPECT_LT(metres(at(i).first, at(i).second, lat, lon), 0.01) << file << " item " << i;
      ASSERT_EQ(items[i - 1]["command"], 16) << file << " item " << i;
      EXPECT_NEAR(metres(at(i - 1).first, at(i - 1).second, lat, lon), off, 0.01) << file;
    }
    const nlohmann::json& rally = plan["rallyPoints"]["points"];
    ASSERT_EQ(rally.size(), 1u) << file;
    EXPECT_LT(metres(rally[0][0], rally[0][1], lat, lon), 0.01) << file;
  }
  EXPECT_GE(landings, 1);

  GDALAllRegister();
  GDALDataset* vector = GDALDataset::FromHandle(
      GDALOpenEx(path("m.geojson").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
  ASSERT_TRUE(vector);
  int stations = 0, take_offs = 0, line_landings = 0;
  bool after_landing = true;  // the first leg takes off
  std::pair<double, double> route_end{0, 0};
  for (int l = 0; l < vector->GetLayerCount(); ++l) {
    for (auto& feature : *vector->GetLayer(l)) {
      const std::string role = feature->GetFieldAsString("role");
      if (role == "path") {
        // The lines run from and to the station too, not from its cell's centre.
        const OGRLineString* line = feature->GetGeometryRef()->toLineString();
        ASSERT_GE(line->getNumPoints(), 2);
        if (after_landing) {
          ++take_offs;
          EXPECT_LT(metres(line->getY(0), line->getX(0), lat, lon), 0.01)
              << feature->GetFieldAsString("name");
        }
        route_end = {line->getY(line->getNumPoints() - 1), line->getX(line->getNumPoints() - 1)};
        after_landing = feature->GetFieldAsInteger("recharges") > 0;
        if (after_landing) {
          ++line_landings;
          const int last = line->getNumPoints() - 1;
          EXPECT_LT(metres(line->getY(last), line->getX(last), lat, lon), 0.01)
              << feature->GetFieldAsString("name");
        }
      }
      if (role != "station") continue;
      ++stations;
      const OGRPoint* p = feature->GetGeometryRef()->toPoint();
      EXPECT_LT(metres(p->getY(), p->getX(), lat, lon), 0.01);
    }
  }
  GDALClose(vector);
  EXPECT_EQ(stations, 1);
  EXPECT_EQ(take_offs, static_cast<int>(plans.size()));
  // Every mission lands on the station, the last one where the route ends.
  EXPECT_EQ(line_landings + 1, landings);
  EXPECT_LT(metres(route_end.first, route_end.second, lat, lon), 0.01);
}

// Fuzzing finding: a route whose recorded settings have a dose larger than the tank made the
// replay (info, export) throw a PlanningError, an exit 3 "planning failed" for a bad input file.
TEST(RouteCheck, RecordedSettingsNoFlightCanHaveAreAnInputError) {
  const grid::TaskMap map = grid::parseMap("S1\n", "m.map");
  grid::Route route;
  route.planner = "tsp";
  route.planners = {"tsp"};
  route.energy_units = "cells";
  route.settings = {{"energy", {{"units", "cells"}, {"dose_per_cell", 5.2},
                                {"payload_capacity", 0.6}}}};
  try {
    cli::validateRouteAsPlanned(map, route, "r.json");
    FAIL() << "expected InputError";
  } catch (const hcpp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.json (settings): energy.dose_per_cell (5.2) exceeds"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hcpp::testing
