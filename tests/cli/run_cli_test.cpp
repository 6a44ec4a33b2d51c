#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

class RunCli : public TempDirTest {
 protected:
  std::string sampleArgs() const {
    const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
    return data +
           "changchun_ccc.tif --cell-size 150 --set uav.swath_m=150 uav.application_rate_l_ha=10 "
           "--aoi " +
           data + "field_boundary.geojson --obstacles " + data + "obstacles.geojson --stations " +
           data + "stations.geojson";
  }
  // The sample raster cut to the parcel at the default cell size (the swath), planned by tsp;
  // `options` go between the raster and the boundary.
  std::string parcelJob(const std::string& options = "") const {
    const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
    return "run " + data + "changchun_ccc.tif " + (options.empty() ? "" : options + " ") +
           "--aoi " + data + "parcel_boundary.geojson --algo tsp";
  }
};

TEST_F(RunCli, WholeJobThenEveryStageSkippedOnARerun) {
  const std::string out = path("out");
  CommandResult r = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int sorties = nlohmann::json::parse(readAll(out + "/route.json"))["metrics"]["sorties"];
  const std::string first_mission =
      sorties < 100 ? "route.sortie-01.plan" : "route.sortie-001.plan";  // as many digits as needed
  for (const std::string& file :
       {std::string("taskmap.tif"), std::string("taskmap.qml"), std::string("taskmap.png"),
        std::string("route.json"), std::string("route.geojson"), std::string("route.kml"),
        first_mission, std::string("route.png"), std::string("summary.md")}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << file;
  }
  const std::string summary = readAll(out + "/summary.md");
  EXPECT_NE(summary.find("status               complete"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| priority 1 |"), std::string::npos) << summary;
  // What the levels are: the task map's own record of how they were made.
  EXPECT_NE(summary.find("- levels: paper CCC thresholds"), std::string::npos) << summary;
  EXPECT_NE(summary.find("highest values are level 1"), std::string::npos) << summary;
  // The obstacle and station files the map was made with, for the operator to check.
  EXPECT_NE(summary.find("- obstacles: `" + std::string(HCPP_SOURCE_DIR) +
                         "/sample_data/obstacles.geojson`, grown by 3 m"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("/sample_data/stations.geojson`"), std::string::npos) << summary;
  // Sorties take off and land at the stations of stations.geojson, named and placed.
  EXPECT_NE(summary.find("| 1 | station 1 (43.8"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| take-off (lat, lon) | lands (lat, lon) |"), std::string::npos);
  // What the missions' boom puts down, against the field inside its boundary.
  EXPECT_NE(summary.find("Spray footprint of the missions: "), std::string::npos) << summary;
  EXPECT_NE(summary.find("ha to spray (the task cells inside the field boundary), "),
            std::string::npos)
      << summary;
  EXPECT_NE(r.err.find("hcpp run: spray footprint of the missions: "), std::string::npos) << r.err;

  CommandResult again = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("== task map: up to date, skipped"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("== route: up to date, skipped"), std::string::npos) << again.err;
  // Nothing changed, so neither does the summary (the missions' turns and items stay in it).
  EXPECT_EQ(readAll(out + "/summary.md"), summary);
  // Without it, the rerun writes it again, with the items read back from the missions.
  std::filesystem::remove(out + "/summary.md");
  ASSERT_EQ(runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + out).exit_code, 0);
  EXPECT_NE(readAll(out + "/summary.md").find(" items)"), std::string::npos);

  // A changed option re-runs the stages after it.
  CommandResult changed = runHcppBinary("run " + sampleArgs() + " --algo astar -o " + out);
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(changed.err.find("== task map: up to date, skipped"), std::string::npos);
  EXPECT_NE(changed.err.find("== route (astar)"), std::string::npos) << changed.err;

  // A config file that changes only the UAV re-plans without classifying the raster again; one
  // that changes a task-map setting classifies it again.
  write("uav.json", R"({"uav": {"reserve": 0.25}})");
  CommandResult uav = runHcppBinary("run " + sampleArgs() + " --algo astar --config " +
                                    path("uav.json") + " -o " + out);
  ASSERT_EQ(uav.exit_code, 0) << uav.err;
  EXPECT_NE(uav.err.find("== task map: up to date, skipped"), std::string::npos) << uav.err;
  EXPECT_NE(uav.err.find("== route (astar)"), std::string::npos) << uav.err;
  write("uav.json", R"({"uav": {"reserve": 0.25}, "taskmap": {"min_patch_cells": 2}})");
  CommandResult levels = runHcppBinary("run " + sampleArgs() + " --algo astar --config " +
                                       path("uav.json") + " -o " + out);
  ASSERT_EQ(levels.exit_code, 0) << levels.err;
  EXPECT_EQ(levels.err.find("== task map: up to date"), std::string::npos) << levels.err;
}

// The resume rule knows what a task map is made of: a file's role (the same points as stations,
// then as obstacles), a sidecar GDAL reads with the raster (.aux.xml); and a task map rebuilt
// byte for byte (a station spelt with more digits) keeps the route made from it.
TEST_F(RunCli, ResumeSeesRolesAndSidecarsAndKeepsARouteOfTheSameTaskMap) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  std::filesystem::copy_file(data + "changchun_ccc.tif", path("ccc.tif"));
  write("pole.geojson",
        R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},)"
        R"( "geometry": {"type": "Point", "coordinates": [125.3925, 43.809]}}]})");
  const std::string job = "run " + path("ccc.tif") + " --aoi " + data +
                          "parcel_boundary.geojson -o " + path("out") + " ";
  const auto redone = [](const CommandResult& r, const std::string& stage) {
    return r.err.find("== " + stage + ": up to date, skipped") == std::string::npos;
  };
  CommandResult first = runHcppBinary(job + "--stations " + path("pole.geojson"));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  CommandResult role = runHcppBinary(job + "--obstacles " + path("pole.geojson"));
  ASSERT_EQ(role.exit_code, 0) << role.err;
  EXPECT_TRUE(redone(role, "task map")) << role.err;
  EXPECT_TRUE(redone(role, "route")) << role.err;
  const nlohmann::json map =
      nlohmann::json::parse(runHcppBinary("info " + path("out/taskmap.tif") + " --json").out);
  EXPECT_GT(map.value("obstacle_cells", 0), 0) << map.dump();

  // A scale in the raster's .aux.xml is part of the raster as GDAL reads it.
  write("ccc.tif.aux.xml",
        "<PAMDataset><PAMRasterBand band=\"1\"><Scale>0.5</Scale></PAMRasterBand></PAMDataset>");
  CommandResult sidecar = runHcppBinary(job + "--obstacles " + path("pole.geojson"));
  ASSERT_NE(sidecar.exit_code, 1) << sidecar.err;
  EXPECT_TRUE(redone(sidecar, "task map")) << sidecar.err;
  std::filesystem::remove(path("ccc.tif.aux.xml"));

  CommandResult station = runHcppBinary(job + "--station 125.38982,43.80901");
  ASSERT_EQ(station.exit_code, 0) << station.err;
  const std::string route = readAll(path("out/route.json"));
  CommandResult spelt = runHcppBinary(job + "--station 125.389820,43.809010");
  ASSERT_EQ(spelt.exit_code, 0) << spelt.err;
  EXPECT_TRUE(redone(spelt, "task map")) << spelt.err;
  EXPECT_FALSE(redone(spelt, "route")) << spelt.err;
  EXPECT_EQ(readAll(path("out/route.json")), route);
  // An export setting reaches the missions, not the route.
  CommandResult higher = runHcppBinary(job +
                                       "--station 125.389820,43.809010 --set "
                                       "export.altitude_m=5");
  ASSERT_EQ(higher.exit_code, 0) << higher.err;
  EXPECT_FALSE(redone(higher, "route")) << higher.err;
  EXPECT_TRUE(redone(higher, "exports and picture")) << higher.err;

  // A --start and no station: the summary calls it the start.
  CommandResult start =
      runHcppBinary("run " + path("ccc.tif") + " --aoi " + data +
                    "parcel_boundary.geojson --start 125.38982,43.80901 -o " + path("started"));
  ASSERT_EQ(start.exit_code, 0) << start.err;
  const std::string summary = readAll(path("started/summary.md"));
  EXPECT_NE(summary.find("| 1 | start (43.80901"), std::string::npos) << summary;
}

// summary.md says which model planned: the shipped one with no training, or one fine-tuned from
// it (--init general), and how many of the route's steps each part flew.
TEST_F(RunCli, LearnedRunSaysWhichModelPlanned) {
  const std::string out = path("out");
  CommandResult shipped =
      runHcppBinary("run " + sampleArgs() + " --preset paper --algo moe-d3qn -o " + out);
  ASSERT_EQ(shipped.exit_code, 0) << shipped.err;
  EXPECT_NE(shipped.err.find("== training: none"), std::string::npos) << shipped.err;
  std::string summary = readAll(out + "/summary.md");
  EXPECT_NE(summary.find("- model: the shipped general model"), std::string::npos) << summary;
  EXPECT_NE(summary.find(" came from moe-d3qn"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("finished by"), std::string::npos) << summary;

  CommandResult tuned =
      runHcppBinary("run " + sampleArgs() +
                    " --preset paper --algo moe-d3qn --init general --steps 20 --set "
                    "training.demo_pretrain=3 -o " +
                    out);
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  EXPECT_NE(tuned.err.find("== task map: up to date, skipped"), std::string::npos) << tuned.err;
  EXPECT_NE(tuned.err.find("== training moe-d3qn"), std::string::npos) << tuned.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/model.pt"));
  summary = readAll(out + "/summary.md");
  EXPECT_NE(summary.find("- model: `model.pt`, fine-tuned on this field from"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("for 20 steps"), std::string::npos) << summary;
}

// What a user has: a raster and a field boundary, nothing else. The take-off point becomes the
// home base, and every sortie gets its own mission.
TEST_F(RunCli, FieldBoundaryOnlyGivesOneMissionPerSortieAndAnOperatorsSummary) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const std::string out = path("out");
  const CommandResult r =
      runHcppBinary("run " + data + "changchun_ccc.tif --cell-size 60 --set uav.swath_m=60 --aoi " +
                    data + "field_boundary.geojson --algo tsp -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("home base"), std::string::npos) << r.out;
  const nlohmann::json route = nlohmann::json::parse(readAll(out + "/route.json"));
  ASSERT_EQ(route["status"], "complete");
  const int sorties = route["metrics"]["sorties"];
  ASSERT_GT(sorties, 1);  // 0.36 ha cells at 15 L/ha: 7 cells per 40 L tank
  for (int i = 1; i <= sorties; ++i) {
    const std::size_t width = std::max<std::size_t>(2, std::to_string(sorties).size());
    std::string number = std::to_string(i);
    number.insert(0, width - number.size(), '0');
    const std::string name = "/route.sortie-" + number + ".plan";
    ASSERT_TRUE(std::filesystem::exists(out + name)) << name;
    const nlohmann::json plan = nlohmann::json::parse(readAll(out + name));
    const auto& items = plan["mission"]["items"];
    EXPECT_LE(items.size(), 700u) << name;
    EXPECT_EQ(items.front()["command"], 22) << name;  // take-off
    EXPECT_EQ(items.back()["command"], 21) << name;   // land: every sortie ends at home
    // The planned speeds: transit (uav.transit_speed_m_s) until the sprayer opens, then the
    // spraying speed (uav.spray_speed_m_s) the dose per hectare was planned for.
    EXPECT_EQ(items[1]["command"], 178) << name;
    EXPECT_EQ(items[1]["params"][1], 10.0) << name;
    for (std::size_t k = 0; k + 1 < items.size(); ++k) {
      if (items[k]["command"] == 183 && items[k]["params"][1] == 1900) {
        EXPECT_EQ(items[k + 1]["command"], 178) << name;
        EXPECT_EQ(items[k + 1]["params"][1], 7.0) << name;
      }
    }
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/route.plan"));
  const std::string summary = readAll(out + "/summary.md");
  EXPECT_NE(summary.find("## Sorties"), std::string::npos) << summary;
  EXPECT_NE(summary.find("flight time"), std::string::npos);
  EXPECT_NE(summary.find("litres sprayed"), std::string::npos);
  EXPECT_NE(summary.find("| " + std::to_string(sorties) + " | "), std::string::npos);
  EXPECT_NE(summary.find("The missions fly "), std::string::npos) << summary;
}

// A battery-limited parcel (a 400 Wh battery): with full tanks summary.md notes that the battery
// ends the sorties; with uav.auto_load it tells the operator the load the search chose.
TEST_F(RunCli, SummaryTellsTheOperatorWhatToLoad) {
  const std::string job = parcelJob() + " --set uav.battery_wh=400";
  const CommandResult full = runHcppBinary(job + " -o " + path("full"));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_NE(readAll(path("full") + "/summary.md").find("Note: half of the "), std::string::npos);
  const CommandResult searched = runHcppBinary(job + " uav.auto_load=true -o " + path("auto"));
  ASSERT_EQ(searched.exit_code, 0) << searched.err;
  const std::string summary = readAll(path("auto") + "/summary.md");
  // Which UAV, and which settings, the missions are for.
  EXPECT_NE(summary.find("- UAV: battery 400 Wh (20 % kept in reserve), tank 40 L, 15 L/ha, "
                         "swath 11 m, spraying at 7 m/s, transit at 10 m/s"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("- settings: `--set uav.battery_wh=400`, `--set uav.auto_load=true`"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find(" L before every sortie, the first too (uav.auto_load chose it"),
            std::string::npos)
      << summary;
  EXPECT_EQ(summary.find("Note: half of the "), std::string::npos) << summary;
}

// `hcpp run` writes missions, so a cell size off the swath is refused before any work, with
// what to change; at the swath (uav.swath_m set to the cells) it runs.
TEST_F(RunCli, ACellSizeOffTheSwathIsRefusedBeforeAnyWork) {
  const std::string job = parcelJob("--cell-size 4") + " -o " + path("job");
  const CommandResult r = runHcppBinary(job);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cells of 4 m are narrower than the 11 m swath"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("2.75 x the planned dose"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("job") + "/taskmap.tif"));
  // Within the tolerance it runs, and says what the gap between passes does.
  const CommandResult near = runHcppBinary(parcelJob("--cell-size 12") + " -o " + path("near"));
  ASSERT_EQ(near.exit_code, 0) << near.err;
  const std::string note =
      "cells of 12 m with the 11 m swath (uav.swath_m): passes 12 m apart "
      "leave a strip of 1 m unsprayed along each (8.3 % of the field)";
  EXPECT_NE(near.err.find(note), std::string::npos) << near.err;
  EXPECT_NE(readAll(path("near") + "/summary.md").find(note), std::string::npos);
}

// A rerun that plans a new route (another battery) removes what the earlier run made from its
// route before it exports: if the export then fails (here a folder where a mission goes), no
// mission or summary of the other flight is left beside the new route.
TEST_F(RunCli, ANewRouteTakesTheEarlierRunsMissionsAwayBeforeItsOwnAreWritten) {
  const std::string job = parcelJob() + " -o " + path("job");
  const CommandResult first = runHcppBinary(job);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(std::filesystem::exists(path("job") + "/route.sortie-01.plan"));
  ASSERT_TRUE(std::filesystem::exists(path("job") + "/summary.md"));
  // 400 Wh needs more sorties than the default battery's: a folder (not empty, so that no
  // clean-up removes it) stands where the fourth mission goes.
  std::filesystem::create_directories(path("job") + "/route.sortie-04.plan/keep");
  const CommandResult second = runHcppBinary(job + " --set uav.battery_wh=400");
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find("route.sortie-04.plan: is a folder"), std::string::npos) << second.err;
  EXPECT_FALSE(std::filesystem::exists(path("job") + "/route.sortie-01.plan"));
  EXPECT_FALSE(std::filesystem::exists(path("job") + "/summary.md"));
  const nlohmann::json route = nlohmann::json::parse(readAll(path("job") + "/route.json"));
  EXPECT_GT(route["metrics"]["sorties"].get<int>(), 4);
}

// Metres of `layer`'s sprayed lines (spray = 1) outside `boundary`, both in UTM 51N.
double sprayedOutsideM(const std::string& route_geojson, const std::string& boundary_file) {
  GDALAllRegister();
  OGRSpatialReference utm;
  utm.importFromEPSG(32651);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  const auto open = [](const std::string& file) {
    return std::unique_ptr<GDALDataset>(
        GDALDataset::Open(file.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  };
  const auto boundary_ds = open(boundary_file);
  const auto route_ds = open(route_geojson);
  EXPECT_TRUE(boundary_ds && route_ds);
  if (!boundary_ds || !route_ds) return 1e9;
  OGRFeature* field = boundary_ds->GetLayer(0)->GetNextFeature();
  std::unique_ptr<OGRGeometry> boundary(field->GetGeometryRef()->clone());
  OGRFeature::DestroyFeature(field);
  boundary->transformTo(&utm);
  double outside = 0;
  int sprayed_legs = 0;
  OGRLayer* legs = route_ds->GetLayerByName("route");
  EXPECT_NE(legs, nullptr);
  if (!legs) return 1e9;
  for (auto& leg : *legs) {
    if (leg->GetFieldAsInteger("spray") != 1) continue;
    ++sprayed_legs;
    std::unique_ptr<OGRGeometry> line(leg->GetGeometryRef()->clone());
    line->transformTo(&utm);
    std::unique_ptr<OGRGeometry> rest(line->Difference(boundary.get()));
    if (!rest || rest->IsEmpty()) continue;
    const OGRwkbGeometryType type = wkbFlatten(rest->getGeometryType());
    if (type == wkbLineString) outside += rest->toLineString()->get_Length();
    if (type == wkbMultiLineString) outside += rest->toMultiLineString()->get_Length();
  }
  EXPECT_GE(sprayed_legs, 3);  // one per level at least
  return outside;
}

// Border cells count when their centre is in the field, so their outer halves stick out of it:
// the sprayer closes there. No GDAL, PROJ or GEOS chatter on the way either.
TEST_F(RunCli, NothingIsSprayedOutsideTheFieldBoundary) {
  const std::string out = path("out");
  const std::string aoi = std::string(HCPP_SOURCE_DIR) + "/sample_data/parcel_boundary.geojson";
  const CommandResult r = runHcppBinary(parcelJob() + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(sprayedOutsideM(out + "/route.geojson", aoi), 0.01);
  for (const char* noise : {"ERROR ", "Warning ", "GEOS"}) {
    EXPECT_EQ(r.err.find(noise), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find(noise), std::string::npos) << r.out;
  }
}

// Each sortie's missions spray no more than the route counts for it: the sprayer runs at one rate
// from where it opens to where it closes, so spray-on metres x swath x rate, measured in the task
// map's metres, must stay within the route's litres (a move sprays half its length per sprayed
// cell it leaves or enters), or a sortie could need more than its tank. A high rate makes the
// half cells where switches sit count: moving a switch to a cell's corner once broke this.
TEST_F(RunCli, EachSortiesMissionSpraysNoMoreThanTheRouteCounts) {
  const std::string out = path("out");
  const double rate = 200, swath = 11;
  const CommandResult r = runHcppBinary(
      "run " + std::string(HCPP_SOURCE_DIR) + "/sample_data/changchun_ccc.tif --aoi " +
      HCPP_SOURCE_DIR + "/sample_data/parcel_boundary.geojson --stations " + HCPP_SOURCE_DIR +
      "/sample_data/stations.geojson --set uav.application_rate_l_ha=200 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json route = nlohmann::json::parse(readAll(out + "/route.json"));
  const double dose = rate * swath * swath / 1e4;
  std::vector<double> counted;  // per sortie
  bool last_sprayed = false;
  for (const auto& step : route["steps"]) {
    const std::string move = step["move"];
    const double length = move.size() == 2 ? std::sqrt(2.0) : 1.0;
    const bool sprays = step["event"] == "cover";
    const std::size_t sortie = step["segment"].get<int>();
    if (counted.size() <= sortie) counted.resize(sortie + 1, 0.0);
    counted[sortie] += 0.5 * dose * length * ((last_sprayed ? 1 : 0) + (sprays ? 1 : 0));
    last_sprayed = sprays;  // a recharge is no cover: the next sortie starts closed
  }
  ASSERT_GT(counted.size(), 2u);

  GDALAllRegister();
  std::unique_ptr<GDALDataset> map(
      GDALDataset::Open((out + "/taskmap.tif").c_str(), GDAL_OF_RASTER));
  ASSERT_NE(map, nullptr);
  OGRSpatialReference wgs84, grid;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  grid = *map->GetSpatialRef();
  grid.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_grid(
      OGRCreateCoordinateTransformation(&wgs84, &grid));
  ASSERT_NE(to_grid, nullptr);
  std::vector<std::string> missions;  // numbered with as many digits as needed: sorted in order
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("route.sortie-", 0) == 0 && entry.path().extension() == ".plan") {
      missions.push_back(entry.path().string());
    }
  }
  std::sort(missions.begin(), missions.end());
  ASSERT_EQ(missions.size(), counted.size());
  for (std::size_t k = 0; k < counted.size(); ++k) {
    const std::string& name = missions[k];
    const nlohmann::json plan = nlohmann::json::parse(readAll(name));
    bool on = false, have = false;
    double x = 0, y = 0, sprayed_m = 0;
    for (const auto& item : plan["mission"]["items"]) {
      const int command = item["command"];
      const auto& p = item["params"];
      if (command == 183) on = p[1].get<double>() == 1900;
      if (command != 16 && command != 21 && command != 22) continue;
      double px = p[5].get<double>(), py = p[4].get<double>();  // lon, lat
      ASSERT_TRUE(to_grid->Transform(1, &px, &py));
      if (have && on) sprayed_m += std::hypot(px - x, py - y);
      x = px, y = py, have = true;
    }
    EXPECT_LE(sprayed_m * swath * rate / 1e4, counted[k] + 1e-6) << name;
  }
}

// A run refused for its settings replaces nothing, and says that the route and missions already
// in the folder are an earlier run's, so they are not flown as this command's.
TEST_F(RunCli, ARefusedRunNamesTheEarlierRunsFilesItLeaves) {
  const std::string out = path("out");
  ASSERT_EQ(runHcppBinary(parcelJob() + " -o " + out).exit_code, 0);
  const std::string route = readAll(out + "/route.json");
  const CommandResult refused =
      runHcppBinary(parcelJob("--set uav.application_rate_l_ha=3300") + " -o " + out);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_NE(refused.err.find("uav.tank_l"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find(out + " still holds an earlier run's route and "), std::string::npos)
      << refused.err;
  EXPECT_EQ(readAll(out + "/route.json"), route);
  // Refused inside the task-map stage (what the raster cannot give), likewise: the earlier
  // route, its missions and summary stay whole.
  const auto files = [&] {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(out)) {
      if (entry.path().filename() != "run_state.json") {
        names.push_back(entry.path().filename().string() + ":" + readAll(entry.path().string()));
      }
    }
    std::sort(names.begin(), names.end());
    return names;
  };
  const std::vector<std::string> before = files();
  for (const std::string bad : {"--thresholds 100000,230000", "--start 125.5,43.8"}) {
    const CommandResult stage = runHcppBinary(parcelJob(bad) + " -o " + out);
    EXPECT_EQ(stage.exit_code, 2) << bad << "\n" << stage.err;
    EXPECT_NE(stage.err.find(out + " still holds an earlier run's route and "), std::string::npos)
        << bad << "\n"
        << stage.err;
    EXPECT_EQ(files(), before) << bad;
  }
  // In a fresh folder there is nothing to name.
  const CommandResult fresh =
      runHcppBinary(parcelJob("--set uav.application_rate_l_ha=3300") + " -o " + path("new"));
  EXPECT_EQ(fresh.exit_code, 2);
  EXPECT_EQ(fresh.err.find("earlier run"), std::string::npos) << fresh.err;
}

TEST_F(RunCli, ATinyBatteryExitsThreeWithTheReasonAndWritesNoMission) {
  const std::string out = path("out");
  const CommandResult r =
      runHcppBinary("run " + sampleArgs() + " --algo tsp --set uav.battery_wh=20 -o " + out);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("beyond battery range"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no mission written"), std::string::npos) << r.err;
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    EXPECT_NE(entry.path().extension(), ".plan") << entry.path();
  }
  EXPECT_NE(readAll(out + "/summary.md").find("No mission was written"), std::string::npos);
  // A rerun reuses the route (the one resume rule) and decides on it the same way: exit 3.
  const CommandResult again =
      runHcppBinary("run " + sampleArgs() + " --algo tsp --set uav.battery_wh=20 -o " + out);
  EXPECT_EQ(again.exit_code, 3) << again.err;
  EXPECT_NE(again.err.find("== route: up to date, skipped"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("no mission written"), std::string::npos) << again.err;

  // The operator may still want the partial route: then it is flown as asked.
  const CommandResult allowed = runHcppBinary(
      "run " + sampleArgs() + " --algo tsp --set uav.battery_wh=300 --allow-incomplete -o " + out);
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
}

TEST_F(RunCli, BadArguments) {
  const std::string file = write("file.txt", "x");
  CommandResult is_file = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + file);
  EXPECT_EQ(is_file.exit_code, 2);
  EXPECT_NE(is_file.err.find("is a file; give a folder"), std::string::npos) << is_file.err;
  CommandResult unknown = runHcppBinary("run " + sampleArgs() + " --algo nope -o " + path("o"));
  EXPECT_EQ(unknown.exit_code, 1);
  CommandResult model =
      runHcppBinary("run " + sampleArgs() + " --algo tsp --model m.pt -o " + path("o"));
  EXPECT_EQ(model.exit_code, 1);
  EXPECT_NE(model.err.find("does not use a model"), std::string::npos) << model.err;
  CommandResult search =
      runHcppBinary("run " + sampleArgs() + " --algo tsp --search beam:4 -o " + path("o"));
  EXPECT_EQ(search.exit_code, 1);
  EXPECT_NE(search.err.find("--search"), std::string::npos) << search.err;
  CommandResult width =
      runHcppBinary("run " + sampleArgs() + " --algo moe-d3qn --search beam:x -o " + path("o"));
  EXPECT_EQ(width.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(path("o") + "/taskmap.tif"));
  CommandResult train =
      runHcppBinary("run " + sampleArgs() + " --algo tsp --train -o " + path("o"));
  EXPECT_EQ(train.exit_code, 1);
  EXPECT_NE(train.err.find("--train"), std::string::npos) << train.err;
  CommandResult both = runHcppBinary("run " + sampleArgs() +
                                     " --algo moe-d3qn --train --model m.pt -o " + path("o"));
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find("--train"), std::string::npos) << both.err;
  // A load beside the load search: refused before the task map is built.
  CommandResult load = runHcppBinary("run " + sampleArgs() +
                                     " --set uav.auto_load=true uav.load_l=39 -o " + path("o"));
  EXPECT_EQ(load.exit_code, 2);
  EXPECT_NE(load.err.find("uav.auto_load chooses uav.load_l"), std::string::npos) << load.err;
  EXPECT_FALSE(std::filesystem::exists(path("o") + "/taskmap.tif"));
  // --init fine-tunes a model of a learned planner; a classical one, --model beside it, or an
  // algorithm with no shipped model is a usage error, before the task map is built.
  for (const char* init : {" --algo tsp --init general", " --algo d3qn --init general",
                           " --algo moe-d3qn --init general --model m.pt"}) {
    CommandResult r = runHcppBinary("run " + sampleArgs() + init + " -o " + path("o3"));
    EXPECT_EQ(r.exit_code, 1) << init;
    EXPECT_NE(r.err.find("--init"), std::string::npos) << init << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(path("o3") + "/taskmap.tif")) << init;
  }
  CommandResult no_init = runHcppBinary("run " + sampleArgs() + " --algo moe-d3qn --init " +
                                        path("none.pt") + " -o " + path("o4"));
  EXPECT_EQ(no_init.exit_code, 2);
  EXPECT_NE(no_init.err.find("none.pt: file not found"), std::string::npos) << no_init.err;
  EXPECT_FALSE(std::filesystem::exists(path("o4") + "/taskmap.tif"));
  // An input the run would overwrite or delete in its folder (an AOI named route.geojson, a
  // config named summary.md, obstacles named like an earlier run's sortie mission) is refused
  // before any work, and stays as it was.
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  std::filesystem::create_directories(path("o5"));
  const std::string aoi_text = readAll(data + "field_boundary.geojson");
  const std::string aoi = write("o5/route.geojson", aoi_text);
  const std::string config = write("o5/summary.md", "{}");
  const std::string obstacles =
      write("o5/route.sortie-002.plan", readAll(data + "obstacles.geojson"));
  const std::string field = " --aoi " + data + "field_boundary.geojson";
  for (const std::string& extra :
       {" --aoi " + aoi, field + " --config " + config, field + " --obstacles " + obstacles}) {
    CommandResult r = runHcppBinary(
        "run " + data +
        "changchun_ccc.tif --cell-size 150 --set uav.swath_m=150 uav.application_rate_l_ha=10" +
        extra + " --algo tsp -o " + path("o5"));
    EXPECT_EQ(r.exit_code, 2) << extra << ": " << r.err;
    EXPECT_NE(r.err.find("which is also an input"), std::string::npos) << extra << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(path("o5") + "/taskmap.tif")) << extra;
  }
  EXPECT_EQ(readAll(aoi), aoi_text);
  EXPECT_EQ(readAll(config), "{}");
  CommandResult missing = runHcppBinary("run " + path("none.tif") + " --algo tsp -o " + path("o2"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("o2") + "/taskmap.tif"));
}

}  // namespace
}  // namespace hcpp::testing
