// `hcpp render` run as a user would: pictures appear, bad inputs fail with exit 2 and one line.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "../geo/route_test_util.h"
#include "cli_test_util.h"
#include "grid/map_format.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

class RenderCli : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    map_path_ = write("field.map", kFieldMapText);
    grid::writeRouteFile(path("route.json"),
                         walkRoute(grid::readMapFile(map_path_), fieldWaypoints()));
  }
  std::string map_path_;
};

bool isPng(const std::string& path) {
  return readAll(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
}

bool isJpeg(const std::string& path) {
  return readAll(path).rfind("\xff\xd8\xff", 0) == 0;
}

int lineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST_F(RenderCli, DrawsTheMapAloneAndWithARoute) {
  CommandResult map_only = runHcppBinary("render " + map_path_ + " -o " + path("map.png"));
  ASSERT_EQ(map_only.exit_code, 0) << map_only.err;
  EXPECT_TRUE(isPng(path("map.png")));
  CommandResult with_route = runHcppBinary("render " + map_path_ + " --route " +
                                           path("route.json") + " -o " + path("route.png"));
  ASSERT_EQ(with_route.exit_code, 0) << with_route.err;
  EXPECT_TRUE(isPng(path("route.png")));
  EXPECT_NE(readAll(path("map.png")), readAll(path("route.png")));
}

// The name says the format: a .jpg is a JPEG, an upper-case .PNG a PNG, and a name that says a
// format render does not write is refused before the map is read (a missing map is not reported).
TEST_F(RenderCli, WritesTheFormatTheNameSaysAndRefusesOthers) {
  CommandResult jpeg = runHcppBinary("render " + map_path_ + " -o " + path("map.jpg"));
  ASSERT_EQ(jpeg.exit_code, 0) << jpeg.err;
  EXPECT_TRUE(isJpeg(path("map.jpg")));
  CommandResult upper = runHcppBinary("render " + map_path_ + " -o " + path("map.PNG"));
  ASSERT_EQ(upper.exit_code, 0) << upper.err;
  EXPECT_TRUE(isPng(path("map.PNG")));
  CommandResult tif = runHcppBinary("render " + path("none.map") + " -o " + path("map.tif"));
  EXPECT_EQ(tif.exit_code, 1);  // a usage error, as an unknown --format is
  EXPECT_EQ(lineCount(tif.err), 1) << tif.err;
  EXPECT_NE(tif.err.find("-o " + path("map.tif") + ": cannot write a picture as '.tif'"),
            std::string::npos)
      << tif.err;
  EXPECT_FALSE(fs::exists(path("map.tif")));
}

TEST_F(RenderCli, RouteOfAnotherMapIsRefused) {
  write("other.map", "S.1\n...\n");
  CommandResult result = runHcppBinary("render " + path("other.map") + " --route " +
                                       path("route.json") + " -o " + path("fig.png"));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(lineCount(result.err), 1) << result.err;
  EXPECT_NE(result.err.find("is not the one the route was planned on"), std::string::npos)
      << result.err;
  EXPECT_FALSE(fs::exists(path("fig.png")));
}

TEST_F(RenderCli, BadOutputsFailWithExitTwoAndWriteNothing) {
  CommandResult missing_folder =
      runHcppBinary("render " + map_path_ + " -o " + path("no/such/folder/fig.png"));
  EXPECT_EQ(missing_folder.exit_code, 2);
  EXPECT_EQ(lineCount(missing_folder.err), 1) << missing_folder.err;

  const std::string before = readAll(map_path_);
  CommandResult over_input = runHcppBinary("render " + map_path_ + " -o " + map_path_);
  EXPECT_EQ(over_input.exit_code, 2);
  EXPECT_EQ(readAll(map_path_), before);

  CommandResult missing_map = runHcppBinary("render " + path("none.map") + " -o " + path("x.png"));
  EXPECT_EQ(missing_map.exit_code, 2);
  EXPECT_EQ(lineCount(missing_map.err), 1) << missing_map.err;
  EXPECT_FALSE(fs::exists(path("x.png")));
}

}  // namespace
}  // namespace hcpp::testing
