// `hcpp taskmap` run as a user would: every bad input gets exit code 2, one line on stderr that
// names the file or option, and leaves no output file behind.
#include <cpl_vsi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "../geo/geo_test_util.h"
#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

class TaskmapCli : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    RasterSpec spec;  // 10 x 10 cells of 20 m in EPSG:32651, top-left 500000, 4800000
    std::vector<double> values;
    for (int i = 0; i < 100; ++i) values.push_back(i < 50 ? 300000 : 500000);
    writeRaster(path("ccc.tif"), spec, values);
  }


  // Runs `hcpp taskmap ARGS` and checks that it is refused properly.
  void expectRefused(const std::string& args, const std::string& expected, int exit_code = 2) {
    const std::vector<std::string> before = files();
    const CommandResult r = runHcppBinary("taskmap " + args);
    EXPECT_EQ(r.exit_code, exit_code) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(files(), before) << args << ": an output (or temporary file) was left behind";
  }

  std::string lonLat(double x, double y) {
    const auto [lon, lat] = utm51ToLonLat(x, y);
    return num(lon) + "," + num(lat);
  }
};

TEST_F(TaskmapCli, WritesGeoTiffQmlAndPreviewThatInfoReads) {
  const CommandResult r =
      runHcppBinary("taskmap " + path("ccc.tif") + " -o " + path("out.tif") + " --cell-size 20" +
                    " --preview " + path("out.png") + " --station " + lonLat(500010, 4799990));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("10 x 10 cells of 20 m in EPSG:32651, 99 task cells"), std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(path("out.qml")));
  EXPECT_GT(fs::file_size(path("out.png")), 100u);
  const CommandResult info = runHcppBinary("info " + path("out.tif"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("task map (geotiff)"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("priority I      50 cells  2.00 ha"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("priority II     49 cells"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("start       (row 0, col 0) on a charging station"), std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("thresholds: 100000,230000,410000,inf"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("source_size_bytes: "), std::string::npos) << info.out;
}

TEST_F(TaskmapCli, SampleDataMakesAPlannableMap) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const CommandResult r =
      runHcppBinary("taskmap " + data + "changchun_ccc.tif -o " + path("farm.tif") + " --aoi " +
                    data + "field_boundary.geojson --obstacles " + data +
                    "obstacles.geojson --stations " + data + "stations.geojson --cell-size 40");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CommandResult info = runHcppBinary("info --json " + path("farm.tif"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json summary = nlohmann::json::parse(info.out);
  EXPECT_EQ(summary["crs"], "EPSG:32651");
  EXPECT_EQ(summary["stations"].size(), 2u);
  EXPECT_GT(summary["obstacle_cells"].get<int>(), 10);
  for (int k = 0; k < 3; ++k) EXPECT_GT(summary["levels"][k]["cells"].get<int>(), 50) << k;
}

TEST_F(TaskmapCli, MissingOrUnreadableInputs) {
  const std::string out = " -o " + path("out.tif");
  expectRefused(path("missing.tif") + out, path("missing.tif") + ": file not found");
  write("text.tif", "not a raster at all");
  expectRefused(path("text.tif") + out, path("text.tif") + ": not a raster");
  RasterSpec no_crs;
  no_crs.crs = "";
  writeRaster(path("bare.tif"), no_crs, std::vector<double>(100, 300000));
  expectRefused(path("bare.tif") + out, path("bare.tif") + ": the raster has no CRS");
  expectRefused(path("ccc.tif") + out + " --band 3", "band 3 is out of range");
  expectRefused(
      "--index cire --quantiles --b5 " + path("ccc.tif") + ":2 --b8a " + path("ccc.tif") + out,
      "--b5 " + path("ccc.tif") + ": band 2 is out of range");
}

TEST_F(TaskmapCli, BadAreaOfInterest) {
  const std::string base = path("ccc.tif") + " -o " + path("out.tif") + " --aoi ";
  write("far.geojson", geoJson({polygonJson(600000, 4700000, 601000, 4701000)}, 32651));
  expectRefused(base + path("far.geojson"), "does not overlap the raster");
  write("points.geojson", geoJson({pointJson(500050, 4799950)}, 32651));
  expectRefused(base + path("points.geojson"), path("points.geojson") +
                                                   ": the field boundary "
                                                   "has no polygons");
  write("junk.geojson", "{not json");
  expectRefused(base + path("junk.geojson"), "not a vector file");
  // UTM metres in a GeoJSON that does not say so are read as lon/lat: the message says how they
  // were read, what they span and what to do.
  write("untagged.geojson", geoJson({polygonJson(500000, 4799800, 500200, 4800000)}));
  expectRefused(base + path("untagged.geojson"),
                "read as longitude, latitude in degrees (WGS84, longitude first), and these span "
                "x 500000 to 500200, y 4.7998e+06 to 4.8e+06; if they are metres, tag the file's "
                "CRS");
}

// A field boundary as users get it from a farm-management export: zipped.
TEST_F(TaskmapCli, ZippedAoiOpensLikeThePlainFile) {
  const std::string aoi = geoJson({polygonJson(500000, 4799800, 500200, 4800000)}, 32651);
  write("aoi.geojson", aoi);
  const std::string inside = "/vsizip/" + path("aoi.zip") + "/field.geojson";
  VSILFILE* zipped = VSIFOpenL(inside.c_str(), "wb");
  ASSERT_NE(zipped, nullptr);
  ASSERT_EQ(VSIFWriteL(aoi.data(), 1, aoi.size(), zipped), aoi.size());
  VSIFCloseL(zipped);
  std::string outputs[3];
  const std::string aois[3] = {path("aoi.geojson"), path("aoi.zip"), inside};
  for (int i = 0; i < 3; ++i) {
    const CommandResult r = runHcppBinary("taskmap " + path("ccc.tif") + " --cell-size 20 --aoi " +
                                          aois[i] + " -o " + path("out.tif"));
    ASSERT_EQ(r.exit_code, 0) << aois[i] << "\n" << r.err;
    outputs[i] = r.out.substr(r.out.find(':'));  // the summary after the file name
  }
  EXPECT_NE(outputs[0].find("task cells"), std::string::npos) << outputs[0];
  EXPECT_EQ(outputs[1], outputs[0]);
  EXPECT_EQ(outputs[2], outputs[0]);
}

TEST_F(TaskmapCli, BadThresholdsAndCellSizes) {
  const std::string base = path("ccc.tif") + " -o " + path("out.tif");
  expectRefused(base + " --thresholds 100000,90000,410000,inf",
                "--thresholds: values 100000,90000,410000,inf are not strictly increasing");
  expectRefused(base + " --thresholds 100000,230000,410000",
                "--thresholds: 3 values given for 3 levels; give 4");
  expectRefused(base + " --levels 2 --thresholds 1,2,3,4", "--thresholds: 4 values given for 2");
  // A value no command could take is a usage error (1); one the inputs refuse, an input error.
  for (const char* usage : {" --cell-size 0", " --cell-size -5", " --levels 9", " --levels 0"}) {
    const CommandResult r = runHcppBinary("taskmap " + base + usage);
    EXPECT_EQ(r.exit_code, 1) << usage << "\n" << r.err;
    EXPECT_NE(r.err.find(std::string(usage).substr(1, std::string(usage).find(' ', 1) - 1)),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("out.tif")));
  }
  expectRefused(base + " --cell-size 1000",
                "--cell-size 1000: larger than the area (200 m x 200 m)");
  expectRefused(base + " --index ndvi --b4 " + path("ccc.tif") + " --b8 " + path("ccc.tif"),
                "--index ndvi: the paper's CCC thresholds do not fit an index");
}

TEST_F(TaskmapCli, AllNodataRaster) {
  RasterSpec spec;
  spec.has_nodata = true;
  spec.nodata = -1;
  writeRaster(path("empty.tif"), spec, std::vector<double>(100, -1));
  expectRefused(path("empty.tif") + " -o " + path("out.tif"),
                path("empty.tif") + ": every pixel in the area is nodata");
  writeRaster(path("ccc_nan.tif"), RasterSpec{},
              std::vector<double>(100, std::numeric_limits<double>::quiet_NaN()));
  expectRefused(path("ccc_nan.tif") + " -o " + path("out.tif"),
                "every pixel in the area is nodata");
}

TEST_F(TaskmapCli, StationOrStartOutsideTheGridOrOnAnObstacle) {
  write("pole.geojson", geoJson({pointJson(500110, 4799890)}, 32651));  // cell (5, 5)
  const std::string base =
      path("ccc.tif") + " -o " + path("out.tif") + " --cell-size 20 --obstacles " +
      path("pole.geojson");
  expectRefused(base + " --station " + lonLat(510000, 4799890), "--station ");
  expectRefused(base + " --station " + lonLat(510000, 4799890), "outside the task-map grid");
  expectRefused(base + " --start " + lonLat(500110, 4799890), "on an obstacle cell (row 5, col 5)");
  write("stations.geojson", geoJson({pointJson(500110, 4799890)}, 32651));
  expectRefused(base + " --stations " + path("stations.geojson"),
                path("stations.geojson") + ": station 1: on an obstacle cell");
  expectRefused(base + " --station 125.3", "--station '125.3': give WGS84 longitude,latitude");
  // Latitude first: the error says which order would have fitted.
  const auto [lon, lat] = utm51ToLonLat(500110, 4799890);
  expectRefused(base + " --station " + num(lat) + "," + num(lon), "give LONGITUDE,LATITUDE");
  expectRefused(base + " --start " + num(lat) + "," + num(lon), "give LONGITUDE,LATITUDE");
}

TEST_F(TaskmapCli, UnwritableOutputOrOutputEqualToAnInput) {
  const auto size_before = fs::file_size(path("ccc.tif"));
  expectRefused(path("ccc.tif") + " -o " + path("no/such/folder/out.tif"),
                "output folder '" + path("no/such/folder") + "' does not exist");
  expectRefused(path("ccc.tif") + " -o " + path("ccc.tif"), "is also an input");
  EXPECT_EQ(fs::file_size(path("ccc.tif")), size_before);
  write("aoi.geojson", geoJson({polygonJson(500000, 4799800, 500200, 4800000)}, 32651));
  expectRefused(path("ccc.tif") + " -o " + path("out.tif") + " --aoi " + path("aoi.geojson") +
                    " --preview " + path("aoi.geojson"),
                "--preview " + path("aoi.geojson") + ": is also an input");
  expectRefused(
      path("ccc.tif") + " -o " + path("out.tif") + " --preview " + path("gone/preview.png"),
      "--preview");
  // Names of a format the command does not write are usage errors, as an unknown --format is.
  expectRefused(path("ccc.tif") + " -o " + path("out.map"), "give a .tif path", 1);
  // A picture name in a format the preview does not write is refused before the map is built.
  expectRefused(path("ccc.tif") + " -o " + path("out.tif") + " --preview " + path("map.svg"),
                "--preview " + path("map.svg") + ": cannot write a picture as '.svg'", 1);
  EXPECT_FALSE(fs::exists(path("out.tif")));
  // Two outputs on one path, however spelled: the picture would replace the map or its style.
  expectRefused(path("ccc.tif") + " -o " + path("z.tif") + " --preview " + path("z.tif"),
                ": is also the task map's output");
  expectRefused(path("ccc.tif") + " -o z2.tif --preview ./z2.qml",
                ": is also the task map's output");
  EXPECT_FALSE(fs::exists(path("z.tif")));
}

}  // namespace
}  // namespace hcpp::testing
