// `hcpp taskmap --index ccc` and `hcpp run --index ccc` as a user runs them, on a real
// BigEarthNet L2A stack (../shared/realdata) with the SL2P coefficients
// (../shared/snap-biophysical/3_0); skipped when either is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "cli_test_util.h"
#include "grid/taskmap_geotiff.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

class CccCli : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const fs::path shared = fs::path(HCPP_SOURCE_DIR).parent_path() / "shared";
    sl2p_ = (shared / "snap-biophysical" / "3_0").string();
    stack_ = (shared / "realdata" / "bigearthnet_s2l2a_farmland" /
              "S2A_MSIL2A_20170617T113321_36_85_DERIVED_stack20m_B02-B12.tif")
                 .string();
    available_ = fs::is_directory(sl2p_) && fs::exists(stack_);
    // The tests say where the coefficients are; a user's environment must not.
    if (const char* env = std::getenv("HCPP_SL2P_DIR")) saved_env_ = env;
    ::unsetenv("HCPP_SL2P_DIR");
  }
  void TearDown() override {
    if (!saved_env_.empty()) ::setenv("HCPP_SL2P_DIR", saved_env_.c_str(), 1);
    TempDirTest::TearDown();
  }
  // The patch has no angle metadata: plausible angles for 17 June 2017, 11:33 UTC, Ireland.
  std::string cccArgs(const std::string& sun_zenith = "30.8") const {
    return stack_ + " --index ccc --sun-zenith " + sun_zenith +
           " --sun-azimuth 154.9 --view-zenith 5 --view-azimuth 105";
  }
  std::string sl2p_, stack_, saved_env_;
  bool available_ = false;
};

#define SKIP_WITHOUT_DATA()                                                                    \
  if (!available_) {                                                                           \
    GTEST_SKIP() << "needs ../shared/snap-biophysical/3_0 and ../shared/realdata next to the " \
                    "project";                                                                 \
  }

TEST_F(CccCli, TaskmapPrintsAndStoresTheInvalidShare) {
  SKIP_WITHOUT_DATA();
  const CommandResult r = runHcppBinary("taskmap " + cccArgs() + " --sl2p " + sl2p_ +
                                        " --cell-size 20 -o " + path("ccc.tif"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The satellite from the product name, the levels from quantiles, the CCC line.
  EXPECT_NE(r.out.find("CCC (SL2P, S2A): 3600 pixels in the bands, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("% invalid ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ug/cm^2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("levels: equal-count quantiles"), std::string::npos) << r.out;
  const CommandResult info = runHcppBinary("info " + path("ccc.tif"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("ccc_invalid_share: "), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("satellite_source: product name in"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("sl2p_coefficients: " + sl2p_ + "/S2A/LAI_Cab"), std::string::npos)
      << info.out;
}

TEST_F(CccCli, CoefficientsFromTheSettingOrTheEnvironmentAndAOneLineErrorWithout) {
  SKIP_WITHOUT_DATA();
  CommandResult r = runHcppBinary("taskmap " + cccArgs() + " -o " + path("none.tif"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--sl2p: no SL2P coefficient folder given; give --sl2p DIR"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("s2tbx"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(path("none.tif")));

  r = runHcppBinary("taskmap " + cccArgs() + " --set taskmap.sl2p_dir=" + sl2p_ + " -o " +
                    path("setting.tif"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ::setenv("HCPP_SL2P_DIR", sl2p_.c_str(), 1);
  r = runHcppBinary("taskmap " + cccArgs() + " -o " + path("env.tif"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ::unsetenv("HCPP_SL2P_DIR");
}

TEST_F(CccCli, RunReusesTheTaskMapUntilAnAngleChanges) {
  SKIP_WITHOUT_DATA();
  const std::string args = " --sl2p " + sl2p_ + " --algo tsp -o " + path("out");
  CommandResult r = runHcppBinary("run " + cccArgs() + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("CCC (SL2P, S2A)"), std::string::npos) << r.out;
  r = runHcppBinary("run " + cccArgs() + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("== task map: up to date, skipped"), std::string::npos) << r.err;
  r = runHcppBinary("run " + cccArgs("40") + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("== task map: up to date, skipped"), std::string::npos) << r.err;
}

// The patch's stack names its bands (B02 ... B12): an index finds them without band numbers,
// and gives the same task map as the numbers do.
TEST_F(CccCli, AnIndexTakesItsBandsFromTheStacksDescriptions) {
  SKIP_WITHOUT_DATA();
  const CommandResult named =
      runHcppBinary("taskmap " + stack_ + " --index cire --quantiles -o " + path("named.tif"));
  ASSERT_EQ(named.exit_code, 0) << named.err;
  const CommandResult numbered = runHcppBinary(
      "taskmap " + stack_ + " --index cire --b5 4 --b8a 8 --quantiles -o " + path("numbered.tif"));
  ASSERT_EQ(numbered.exit_code, 0) << numbered.err;
  EXPECT_EQ(grid::readTaskMapGeoTiff(path("named.tif")).codes(),
            grid::readTaskMapGeoTiff(path("numbered.tif")).codes());
  const CommandResult info = runHcppBinary("info " + path("named.tif"));
  EXPECT_NE(info.out.find("source_b5_band: 4"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("source_b8a_band: 8"), std::string::npos) << info.out;
}

// With no INPUT the raster is the band files: the summary names them, not an empty input.
TEST_F(CccCli, RunFromBandFilesAloneNamesThemInTheSummary) {
  SKIP_WITHOUT_DATA();
  const CommandResult r = runHcppBinary("run --index cire --b5 " + stack_ + ":4 --b8a " + stack_ +
                                        ":8 --quantiles --algo tsp -o " + path("bands"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = readAll(path("bands/summary.md"));
  EXPECT_NE(summary.find("- input: --b5 `" + stack_ + ":4`, --b8a `" + stack_ + ":8`"),
            std::string::npos)
      << summary;
}

}  // namespace
}  // namespace hcpp::testing
