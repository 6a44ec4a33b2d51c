// The SL2P LAI_Cab evaluator against the S2 Toolbox's own reference cases, and its coefficient
// folder checks. The coefficients are GPL and not in the repository: the tests read them from
// ../shared/snap-biophysical/ next to the project and skip when it is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "geo/sl2p.h"
#include "geo_test_util.h"
#include "grid/errors.h"
#include "sl2p_test_util.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

// Copies one satellite's LAI_Cab folder so a test can damage it.
fs::path copyLaiCab(const std::string& from, const fs::path& to, const std::string& sat) {
  const fs::path dst = to / sat / "LAI_Cab";
  fs::create_directories(dst);
  for (const auto& entry : fs::directory_iterator(fs::path(from) / sat / "LAI_Cab")) {
    fs::copy_file(entry.path(), dst / entry.path().filename());
    fs::permissions(dst / entry.path().filename(), fs::perms::owner_write, fs::perm_options::add);
  }
  return dst;
}

struct Agreement {
  int rows = 0, within = 0;
  double worst = 0;
};

// Every row of LAI_Cab_TestCases (11 inputs, the processor's output) through both entry
// points: the one-pixel form with the row's own angles, and the scene form (one set of angles
// per call, as a raster is evaluated). Two thirds of the rows lie outside the definition domain,
// for which the processor still outputs (and flags) a value: the domain check is left out here
// and tested on its own below.
Agreement runTestCases(const std::string& dir, geo::Satellite sat, bool scene_form) {
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(dir, sat);
  const auto cases = geo::readSl2pTable(net.folder() + "/LAI_Cab_TestCases");
  Agreement a;
  for (const auto& row : cases) {
    EXPECT_EQ(row.size(), 12u);
    double ccc = 0;
    if (scene_form) {
      // The file gives cosines; the scene form takes angles in degrees.
      geo::ViewSunAngles angles;
      angles.view_zenith = std::acos(row[8]) * 180 / M_PI;
      angles.sun_zenith = std::acos(row[9]) * 180 / M_PI;
      angles.sun_azimuth = std::acos(std::clamp(row[10], -1.0, 1.0)) * 180 / M_PI;
      angles.view_azimuth = 0;
      float bands[8];
      const float* pointers[8];
      for (int b = 0; b < 8; ++b) {
        bands[b] = static_cast<float>(row[b]);
        pointers[b] = &bands[b];
      }
      float out = 0;
      geo::Sl2pStatus status = geo::Sl2pStatus::Valid;
      net.evaluate(pointers, 1, angles, &out, &status, nullptr,
                   geo::Sl2pNetwork::Checks::OutputOnly);
      ccc = out;
    } else {
      ccc = net.evaluate(row.data(), nullptr, geo::Sl2pNetwork::Checks::OutputOnly);
    }
    ++a.rows;
    // The file has NaN for some rows (S2A: 39), where the processor gives no value: agreement
    // is NaN there too. Otherwise an invalid pixel (NaN) counts as a miss.
    const double diff = std::isnan(row[11]) ? (std::isnan(ccc) ? 0.0 : 1e9)
                        : std::isnan(ccc)   ? std::numeric_limits<double>::infinity()
                                            : std::abs(ccc - row[11]);
    if (diff <= 0.1) ++a.within;
    a.worst = std::max(a.worst, diff);
  }
  return a;
}

TEST(Sl2p, MatchesTheToolboxTestCasesForS2AAndS2B) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  for (geo::Satellite sat : {geo::Satellite::S2A, geo::Satellite::S2B}) {
    for (bool scene_form : {false, true}) {
      const Agreement a = runTestCases(dir, sat, scene_form);
      RecordProperty(std::string(geo::satelliteName(sat)) + (scene_form ? "_scene" : "_pixel"),
                     std::to_string(a.within) + "/" + std::to_string(a.rows) + " worst " +
                         std::to_string(a.worst));
      // The S2A file has 41 472 rows, the S2B one 152.
      EXPECT_EQ(a.rows, sat == geo::Satellite::S2A ? 41472 : 152) << geo::satelliteName(sat);
      // At least 99.9 % within 0.1 ug/cm^2 (the file's outputs are rounded to ~5 digits).
      EXPECT_GE(a.within, static_cast<int>(std::ceil(0.999 * a.rows)))
          << geo::satelliteName(sat) << (scene_form ? " scene form" : " one-pixel form") << ": "
          << a.within << " of " << a.rows << " within 0.1, worst " << a.worst;
    }
  }
}

TEST(Sl2p, TestCasesOutsideTheDefinitionDomainAreInvalidWithEveryCheck) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(dir, geo::Satellite::S2A);
  const auto cases = geo::readSl2pTable(net.folder() + "/LAI_Cab_TestCases");
  int inside = 0, agree = 0;
  for (const auto& row : cases) {
    geo::Sl2pStatus status;
    const double all = net.evaluate(row.data(), &status);
    const double output = net.evaluate(row.data(), nullptr, geo::Sl2pNetwork::Checks::OutputOnly);
    if (status == geo::Sl2pStatus::Valid) {
      ++inside;
      agree += all == output;
    } else {
      EXPECT_TRUE(std::isnan(all));
    }
  }
  // About a third of the rows are inside the grid (13 781; an awk count over the files gave
  // 13 787, the difference being rounding at cell edges).
  EXPECT_GT(inside, cases.size() * 30 / 100);
  EXPECT_LT(inside, cases.size() * 37 / 100);
  EXPECT_EQ(agree, inside);
}

TEST(Sl2p, FlagsInputsOutsideTheDefinitionDomain) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(dir, geo::Satellite::S2A);
  const auto cases = geo::readSl2pTable(net.folder() + "/LAI_Cab_TestCases");
  // The first test case inside the domain.
  geo::Sl2pStatus status = geo::Sl2pStatus::NoData;
  std::vector<double> row;
  for (const auto& c : cases) {
    if (std::isfinite(net.evaluate(c.data(), &status))) {
      row.assign(c.begin(), c.begin() + 11);
      break;
    }
  }
  ASSERT_FALSE(row.empty());
  EXPECT_EQ(status, geo::Sl2pStatus::Valid);
  // Reflectance above any band's range (B3 of a cloud).
  row[0] = 0.9;
  EXPECT_TRUE(std::isnan(net.evaluate(row.data(), &status)));
  EXPECT_EQ(status, geo::Sl2pStatus::OutOfRange);
  // Every band in its range, but a combination no vegetation has: bright visible, dark NIR.
  const double inside_ranges_outside_hull[11] = {0.2,  0.25, 0.3,    0.05,   0.03,   0.02,
                                                 0.45, 0.45, row[8], row[9], row[10]};
  EXPECT_TRUE(std::isnan(net.evaluate(inside_ranges_outside_hull, &status)));
  EXPECT_EQ(status, geo::Sl2pStatus::OutsideHull);
  // Flagging only: the network's output is kept, the status still says why.
  const double output =
      net.evaluate(inside_ranges_outside_hull, nullptr, geo::Sl2pNetwork::Checks::OutputOnly);
  const double kept =
      net.evaluate(inside_ranges_outside_hull, &status, geo::Sl2pNetwork::Checks::FlagDomain);
  if (std::isfinite(output)) {
    EXPECT_EQ(kept, output);
    EXPECT_EQ(status, geo::Sl2pStatus::OutsideHull);
  } else {
    EXPECT_TRUE(std::isnan(kept));
    EXPECT_TRUE(status == geo::Sl2pStatus::OutputTooLow ||
                status == geo::Sl2pStatus::OutputTooHigh);
  }
}

TEST(Sl2p, SceneFormSkipsNoDataAndCountsEveryStatus) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(dir, geo::Satellite::S2B);
  // Reflectances of the S2A cases (41 472 rows; S2B's file has 152).
  const auto cases = geo::readSl2pTable(dir + "/S2A/LAI_Cab/LAI_Cab_TestCases");
  // 600 pixels: test-case bands, every third one a cloud (B3 0.9), every fifth nodata.
  const std::size_t n = 600;
  std::vector<std::vector<float>> bands(8, std::vector<float>(n));
  std::vector<geo::Sl2pStatus> status(n, geo::Sl2pStatus::Valid);
  for (std::size_t i = 0; i < n; ++i) {
    for (int b = 0; b < 8; ++b) bands[b][i] = static_cast<float>(cases[i][b]);
    if (i % 3 == 0) bands[0][i] = 0.9f;
    if (i % 5 == 0) status[i] = geo::Sl2pStatus::NoData;
  }
  const float* pointers[8];
  for (int b = 0; b < 8; ++b) pointers[b] = bands[b].data();
  geo::ViewSunAngles angles{35, 150, 5, 105};
  std::vector<float> ccc(n);
  geo::Sl2pCounts counts;
  net.evaluate(pointers, n, angles, ccc.data(), status.data(), &counts);
  EXPECT_EQ(counts.total(), static_cast<long long>(n));
  EXPECT_EQ(counts[geo::Sl2pStatus::NoData], 120);  // i % 5 == 0
  // The clouds (i % 3 == 0 but not % 5), and a few test cases below a band's minimum.
  EXPECT_GE(counts[geo::Sl2pStatus::OutOfRange], 200 - 40);
  EXPECT_LE(counts[geo::Sl2pStatus::OutOfRange], 200 - 40 + 5);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 3 == 0 && i % 5 != 0) {
      EXPECT_EQ(status[i], geo::Sl2pStatus::OutOfRange) << i;
    }
    if (status[i] == geo::Sl2pStatus::Valid) {
      EXPECT_GE(ccc[i], net.outputMin());
      EXPECT_LE(ccc[i], net.outputMax());
      // The scene form agrees with the one-pixel form for the same angles.
      double in[11];
      for (int b = 0; b < 8; ++b) in[b] = bands[b][i];
      in[8] = std::cos(5 * M_PI / 180), in[9] = std::cos(35 * M_PI / 180);
      in[10] = std::cos(45 * M_PI / 180);
      EXPECT_NEAR(ccc[i], net.evaluate(in), 1e-3) << i;
    } else {
      EXPECT_TRUE(std::isnan(ccc[i])) << i;
    }
  }
  EXPECT_GT(counts[geo::Sl2pStatus::Valid], 50);
}

class Sl2pFolder : public GeoTempDir {};

TEST_F(Sl2pFolder, AcceptsTheAuxdataLayoutsAndNamesTheMissingOne) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  // The 3_0 folder itself, its parent (a SNAP auxdata "biophysical" folder holds 3_0), and the
  // LAI_Cab folder.
  const fs::path parent = fs::path(dir).parent_path();
  EXPECT_EQ(geo::sl2pCoefficientFolder(dir, geo::Satellite::S2B),
            (fs::path(dir) / "S2B" / "LAI_Cab").string());
  EXPECT_EQ(geo::sl2pCoefficientFolder(parent.string(), geo::Satellite::S2A),
            (parent / "3_0" / "S2A" / "LAI_Cab").string());
  const std::string lai_cab = (fs::path(dir) / "S2A" / "LAI_Cab").string();
  EXPECT_EQ(geo::sl2pCoefficientFolder(lai_cab, geo::Satellite::S2A), lai_cab);
  // Only S2A copied: asking for S2B says which and where to get it, in one line.
  copyLaiCab(dir, dir_, "S2A");
  EXPECT_NO_THROW(geo::Sl2pNetwork::load(dir_.string(), geo::Satellite::S2A));
  const std::string missing =
      messageOf([&] { geo::Sl2pNetwork::load(dir_.string(), geo::Satellite::S2B, "--sl2p"); });
  EXPECT_NE(missing.find("--sl2p"), std::string::npos) << missing;
  EXPECT_NE(missing.find("S2B/LAI_Cab"), std::string::npos) << missing;
  EXPECT_NE(missing.find("s2tbx"), std::string::npos) << missing;
  EXPECT_EQ(missing.find('\n'), std::string::npos) << missing;
  const std::string none = messageOf([&] { geo::Sl2pNetwork::load("", geo::Satellite::S2A); });
  EXPECT_NE(none.find("--sl2p DIR"), std::string::npos) << none;
}

TEST_F(Sl2pFolder, RefusesMissingAndDamagedFilesByName) {
  const std::string dir = sl2pDir();
  SKIP_WITHOUT_SL2P(dir);
  const fs::path lai_cab = copyLaiCab(dir, dir_, "S2A");
  fs::remove(lai_cab / "LAI_Cab_DefinitionDomain_Grid");
  std::string message =
      messageOf([&] { geo::Sl2pNetwork::load(dir_.string(), geo::Satellite::S2A); });
  EXPECT_NE(message.find("LAI_Cab_DefinitionDomain_Grid is missing"), std::string::npos) << message;

  fs::copy_file(fs::path(dir) / "S2A" / "LAI_Cab" / "LAI_Cab_DefinitionDomain_Grid",
                lai_cab / "LAI_Cab_DefinitionDomain_Grid");
  writeFile((lai_cab / "LAI_Cab_Weights_Layer1_Bias").string(), "1,2,x,4,5\n");
  message = messageOf([&] { geo::Sl2pNetwork::load(dir_.string(), geo::Satellite::S2A); });
  EXPECT_NE(message.find("LAI_Cab_Weights_Layer1_Bias: line 1: 'x' is not a number"),
            std::string::npos)
      << message;

  writeFile((lai_cab / "LAI_Cab_Weights_Layer1_Bias").string(), "1,2,3,4\n");  // 4 of 5
  message = messageOf([&] { geo::Sl2pNetwork::load(dir_.string(), geo::Satellite::S2A); });
  EXPECT_NE(message.find("LAI_Cab_Weights_Layer1_Bias: expected 1 rows of 5 comma-separated"),
            std::string::npos)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(Sl2pSatellite, ParsesNamesAndRefusesOthers) {
  EXPECT_EQ(geo::parseSatellite("s2b", "--satellite"), geo::Satellite::S2B);
  EXPECT_EQ(geo::parseSatellite("Sentinel-2A", "--satellite"), geo::Satellite::S2A);
  const std::string message = messageOf([] { geo::parseSatellite("S2C", "--satellite"); });
  EXPECT_NE(message.find("--satellite 'S2C'"), std::string::npos) << message;
}

}  // namespace
}  // namespace hcpp::testing
