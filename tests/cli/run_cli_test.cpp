#include <gtest/gtest.h>

#include <filesystem>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

class RunCli : public TempDirTest {
 protected:
  std::string sampleArgs() const {
    const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
    return data + "changchun_ccc.tif --cell-size 150 --aoi " + data +
           "field_boundary.geojson --obstacles " + data + "obstacles.geojson --stations " + data +
           "stations.geojson";
  }
};

TEST_F(RunCli, WholeJobThenEveryStageSkippedOnARerun) {
  const std::string out = path("out");
  CommandResult r = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"taskmap.tif", "taskmap.qml", "taskmap.png", "route.json",
                           "route.geojson", "route.kml", "route.sortie-01.plan", "route.png", "summary.md"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << file;
  }
  const std::string summary = readAll(out + "/summary.md");
  EXPECT_NE(summary.find("status               complete"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| priority 1 |"), std::string::npos) << summary;

  CommandResult again = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("== task map: up to date, skipped"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("== route: up to date, skipped"), std::string::npos) << again.err;

  // A changed option re-runs the stages after it.
  CommandResult changed = runHcppBinary("run " + sampleArgs() + " --algo astar -o " + out);
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(changed.err.find("== task map: up to date, skipped"), std::string::npos);
  EXPECT_NE(changed.err.find("== route (astar)"), std::string::npos) << changed.err;
}

TEST_F(RunCli, BadArguments) {
  const std::string file = write("file.txt", "x");
  CommandResult is_file = runHcppBinary("run " + sampleArgs() + " --algo tsp -o " + file);
  EXPECT_EQ(is_file.exit_code, 2);
  EXPECT_NE(is_file.err.find("is a file; give a folder"), std::string::npos) << is_file.err;
  CommandResult unknown = runHcppBinary("run " + sampleArgs() + " --algo nope -o " + path("o"));
  EXPECT_EQ(unknown.exit_code, 1);
  CommandResult model = runHcppBinary("run " + sampleArgs() + " --algo tsp --model m.pt -o " +
                                      path("o"));
  EXPECT_EQ(model.exit_code, 1);
  EXPECT_NE(model.err.find("does not use a model"), std::string::npos) << model.err;
  CommandResult missing = runHcppBinary("run " + path("none.tif") + " --algo tsp -o " + path("o2"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("o2") + "/taskmap.tif"));
}

}  // namespace
}  // namespace hcpp::testing
