// `hcpp export` run as a user would: files appear beside each other, bad inputs fail with exit 2,
// one line on stderr, and nothing written.
#include <algorithm>
#include <filesystem>

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../geo/route_test_util.h"
#include "cli_test_util.h"
#include "grid/map_format.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

class ExportCli : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    map_path_ = write("field.map", kFieldMapText);
    route_ = walkRoute(grid::readMapFile(map_path_), fieldWaypoints());
    route_.map_path = "field.map";  // relative: resolved next to the route file
    grid::writeRouteFile(path("route.json"), route_);
  }
  void expectFailure(const std::string& args, const std::string& message_part) {
    const std::vector<std::string> before = files();
    const CommandResult result = runHcppBinary(args);
    EXPECT_EQ(result.exit_code, 2) << args << "\n" << result.err;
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
  const nlohmann::json plan = nlohmann::json::parse(readAll(path("r.plan")));
  EXPECT_EQ(plan["fileType"], "Plan");
}

TEST_F(ExportCli, AltitudeSpeedAndFormatOptionsReachTheFile) {
  const CommandResult result =
      runHcppBinary("export " + path("route.json") + " -o " + path("mission.txt") +
                    " --format plan --altitude 6.5 --speed 3 --spray-command sprayer");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json plan = nlohmann::json::parse(readAll(path("mission.txt")));
  EXPECT_EQ(plan["mission"]["cruiseSpeed"], 3.0);
  EXPECT_EQ(plan["mission"]["items"][0]["params"][6], 6.5);
  bool sprayer = false;
  for (const auto& item : plan["mission"]["items"]) sprayer = sprayer || item["command"] == 216;
  EXPECT_TRUE(sprayer);
}

TEST_F(ExportCli, TooManyItemsWarnsOnStderrAndStillWrites) {
  const CommandResult result = runHcppBinary("export " + path("route.json") + " -o " +
                                             path("r.waypoints") + " --max-items 4");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.err.find("warning"), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(path("r.waypoints")));
}

TEST_F(ExportCli, MissingOrChangedMapIsRefused) {
  fs::rename(map_path_, path("moved.map"));
  expectFailure("export " + path("route.json") + " -o " + path("r.geojson"), "not found");
  fs::rename(path("moved.map"), map_path_);
  write("field.map", std::string(kFieldMapText) + "..........\n");  // one more row
  expectFailure("export " + path("route.json") + " -o " + path("r.geojson"), "has changed");
  write("other.map", "S.1\n...\n");
  expectFailure(
      "export " + path("route.json") + " --map " + path("other.map") + " -o " + path("r.geojson"),
      "has changed");
}

TEST_F(ExportCli, RouteThatDoesNotFitItsMapIsRefused) {
  grid::Route broken = route_;
  broken.steps[2].cell = {30, 30};
  grid::writeRouteFile(path("broken.json"), broken);
  expectFailure("export " + path("broken.json") + " -o " + path("r.kml"), "outside");
}

TEST_F(ExportCli, UnknownFormatAndUnwritableOutputAreRefused) {
  expectFailure("export " + path("route.json") + " -o " + path("r.shp"), "--format");
  expectFailure("export " + path("route.json") + " -o " + path("r.geojson") + " --format shp",
                "unknown export format");
  expectFailure("export " + path("route.json") + " -o " + path("no/such/dir/r.geojson"),
                "does not exist");
  const std::string route_text = readAll(path("route.json"));
  expectFailure("export " + path("route.json") + " -o " + path("route.json") + " --format geojson",
                "overwrite");
  EXPECT_EQ(readAll(path("route.json")), route_text);
  expectFailure("export " + path("route.json") + " -o " + path("r.plan") + " --altitude -3",
                "altitude_m");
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
  const CommandResult plan =
      runHcppBinary("plan " + path("field.tif") + " --algo tsp -o " + path("field_route.json"));
  ASSERT_NE(plan.exit_code, 1) << plan.err;  // incomplete routes (battery) are fine here
  ASSERT_TRUE(fs::exists(path("field_route.json"))) << plan.err;
  const CommandResult exported = runHcppBinary("export " + path("field_route.json") + " -o " +
                                               path("field.geojson") + " --footprints");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;

  GDALAllRegister();
  auto open = [](const std::string& file) {
    return GDALDataset::FromHandle(
        GDALOpenEx(file.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
  };
  GDALDataset* boundary = open(samples + "field_boundary.geojson");
  GDALDataset* route = open(path("field.geojson"));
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

}  // namespace
}  // namespace hcpp::testing
