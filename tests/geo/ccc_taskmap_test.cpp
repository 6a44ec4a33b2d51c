// --index ccc: CCC per pixel from L2A bands (a stack, band files, a SAFE folder with its
// metadata), the definition-domain and cloud masks, and the task map built from it. Needs the
// SL2P coefficients (../shared/snap-biophysical/3_0); skipped without them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "geo/ccc_raster.h"
#include "geo/s2_product.h"
#include "geo/sl2p.h"
#include "geo/taskmap_builder.h"
#include "geo_test_util.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "sl2p_test_util.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

const char* const kNames[8] = {"B03", "B04", "B05", "B06", "B07", "B8A", "B11", "B12"};
constexpr double kDeg = M_PI / 180;

// A 20 x 20-pixel scene at 20 m: each pixel's bands from a row of the toolbox's test cases
// (reflectance), stored as UInt16 DN = reflectance x 10000 - offset_dn. Pixels of column 0 are
// clouds (B3 0.6, outside the network's range), row 0 column 1 is nodata (0 in every band).
struct Scene {
  static constexpr int kSide = 20;
  std::vector<std::vector<double>> reflectance;  // [band][pixel]
  geo::ViewSunAngles angles{38.0, 160.0, 6.0, 110.0};

  explicit Scene(const std::string& sl2p) {
    // Reflectances of the S2A test cases (41 472 rows; the S2B file has 152).
    const auto cases = geo::readSl2pTable(sl2p + "/S2A/LAI_Cab/LAI_Cab_TestCases");
    reflectance.assign(8, std::vector<double>(kSide * kSide));
    for (int p = 0; p < kSide * kSide; ++p) {
      for (int b = 0; b < 8; ++b) {
        // Rounded to whole DN so the stored scene is exactly the reflectance used below.
        reflectance[b][p] = std::round(cases[p * 7][b] * 10000) / 10000;
      }
      if (p % kSide == 0) reflectance[0][p] = 0.6;
    }
  }
  // Pixel 1, and any pixel with a band that rounds to DN 0 (the L2A nodata value).
  bool nodata(int p) const {
    bool zero = false;
    for (int b = 0; b < 8; ++b) zero = zero || reflectance[b][p] == 0;
    return p == 1 || zero;
  }
  std::vector<double> dn(int band, double offset_dn) const {
    std::vector<double> out(kSide * kSide);
    for (int p = 0; p < kSide * kSide; ++p) {
      out[p] = nodata(p) ? 0 : std::round(reflectance[band][p] * 10000 - offset_dn);
      // With an offset, DN 0 would still be nodata: keep such pixels apart from it.
    }
    return out;
  }
  RasterSpec spec(int bands = 1) const {
    RasterSpec s;
    s.cols = s.rows = kSide;
    s.type = GDT_UInt16;
    s.crs = "EPSG:32633";
    s.transform[0] = 400000, s.transform[3] = 5800000;
    s.bands = bands;
    return s;
  }
  // What the network gives for pixel p with the scene's angles (NaN when invalid).
  double expected(const geo::Sl2pNetwork& net, int p) const {
    double in[11];
    for (int b = 0; b < 8; ++b) in[b] = reflectance[b][p];
    in[8] = std::cos(angles.view_zenith * kDeg);
    in[9] = std::cos(angles.sun_zenith * kDeg);
    in[10] = std::cos((angles.sun_azimuth - angles.view_azimuth) * kDeg);
    return nodata(p) ? NAN : net.evaluate(in);
  }
};

void setDescriptions(const std::string& path, const std::vector<std::string>& names) {
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_Update));
  ASSERT_NE(ds, nullptr);
  for (std::size_t i = 0; i < names.size(); ++i)
    ds->GetRasterBand(i + 1)->SetDescription(names[i].c_str());
  GDALClose(ds);
}

// A JPEG2000 copy of a GeoTIFF, lossless, as in a SAFE product.
void toJp2(const std::string& tif, const std::string& jp2) {
  GDALDataset* src = static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly));
  ASSERT_NE(src, nullptr);
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("JP2OpenJPEG");
  ASSERT_NE(driver, nullptr) << "GDAL has no JP2OpenJPEG driver";
  const char* options[] = {"REVERSIBLE=YES", "QUALITY=100", nullptr};
  GDALDataset* dst =
      driver->CreateCopy(jp2.c_str(), src, FALSE, const_cast<char**>(options), nullptr, nullptr);
  ASSERT_NE(dst, nullptr);
  GDALClose(dst);
  GDALClose(src);
}

class CccTaskMap : public GeoTempDir {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // The scene as one 8-band stack whose band descriptions name the bands.
  std::string writeStack(const Scene& scene) {
    std::vector<double> all;
    for (int b = 0; b < 8; ++b) {
      const auto dn = scene.dn(b, 0);
      all.insert(all.end(), dn.begin(), dn.end());
    }
    const std::string stack = path("stack.tif");
    writeRaster(stack, scene.spec(8), all);
    setDescriptions(stack, {kNames, kNames + 8});
    return stack;
  }

  geo::TaskMapOptions cccOptions(const Scene& scene, const std::string& input) const {
    geo::TaskMapOptions o;
    o.index = geo::ChlorophyllIndex::CCC;
    o.input = input;
    o.sl2p_dir = sl2pDir();
    o.satellite = geo::Satellite::S2B;
    o.sun_zenith = scene.angles.sun_zenith;
    o.sun_azimuth = scene.angles.sun_azimuth;
    o.view_zenith = scene.angles.view_zenith;
    o.view_azimuth = scene.angles.view_azimuth;
    o.cell_size = 20;
    return o;
  }

  // A SAFE folder of the scene: baseline 04.00 with BOA_ADD_OFFSET -1000, 20 m JPEG2000 bands,
  // an SCL band marking row 19 as cloud shadow, and the mean angles in MTD_TL.xml.
  std::string writeSafe(const Scene& scene) {
    const fs::path safe =
        dir_ / "S2B_MSIL2A_20230615T101031_N0509_R022_T33UUU_20230615T131312.SAFE";
    const fs::path r20 =
        safe / "GRANULE" / "L2A_T33UUU_A032736_20230615T101032" / "IMG_DATA" / "R20m";
    fs::create_directories(r20);
    writeFile((safe / "MTD_MSIL2A.xml").string(),
              "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
              "<n1:Level-2A_User_Product xmlns:n1=\"https://psd-14.sentinel2.eo.esa.int\">"
              "<n1:General_Info><Product_Info><PROCESSING_BASELINE>05.09</PROCESSING_BASELINE>"
              "<Datatake datatakeIdentifier=\"x\"><SPACECRAFT_NAME>Sentinel-2B</SPACECRAFT_NAME>"
              "</Datatake></Product_Info><Product_Image_Characteristics>"
              "<QUANTIFICATION_VALUES_LIST><BOA_QUANTIFICATION_VALUE unit=\"none\">10000"
              "</BOA_QUANTIFICATION_VALUE></QUANTIFICATION_VALUES_LIST>"
              "<BOA_ADD_OFFSET_VALUES_LIST>" +
                  [] {
                    std::string s;
                    for (int id = 0; id < 13; ++id) {
                      s += "<BOA_ADD_OFFSET band_id=\"" + std::to_string(id) +
                           "\">-1000</BOA_ADD_OFFSET>";
                    }
                    return s;
                  }() +
                  "</BOA_ADD_OFFSET_VALUES_LIST></Product_Image_Characteristics>"
                  "</n1:General_Info></n1:Level-2A_User_Product>\n");
    auto angle = [](double z, double a) {
      return "<ZENITH_ANGLE unit=\"deg\">" + num(z) +
             "</ZENITH_ANGLE><AZIMUTH_ANGLE unit=\"deg\">" + num(a) + "</AZIMUTH_ANGLE>";
    };
    // View angles per band averaging to the scene's (6 and 110 degrees).
    writeFile((r20.parent_path().parent_path() / "MTD_TL.xml").string(),
              "<?xml version=\"1.0\"?><n1:Level-2A_Tile_ID xmlns:n1=\"x\"><n1:Geometric_Info>"
              "<Tile_Angles><Mean_Sun_Angle>" +
                  angle(scene.angles.sun_zenith, scene.angles.sun_azimuth) +
                  "</Mean_Sun_Angle><Mean_Viewing_Incidence_Angle_List>"
                  "<Mean_Viewing_Incidence_Angle bandId=\"0\">" +
                  angle(5.5, 108) +
                  "</Mean_Viewing_Incidence_Angle><Mean_Viewing_Incidence_Angle bandId=\"1\">" +
                  angle(6.5, 112) +
                  "</Mean_Viewing_Incidence_Angle></Mean_Viewing_Incidence_Angle_List>"
                  "</Tile_Angles></n1:Geometric_Info></n1:Level-2A_Tile_ID>\n");
    for (int b = 0; b < 8; ++b) {
      const std::string tif = path(std::string(kNames[b]) + ".tif");
      writeRaster(tif, scene.spec(), scene.dn(b, -1000));
      toJp2(tif,
            (r20 / ("T33UUU_20230615T101031_" + std::string(kNames[b]) + "_20m.jp2")).string());
    }
    std::vector<double> scl(Scene::kSide * Scene::kSide, 4);  // vegetation
    for (int c = 0; c < Scene::kSide; ++c) scl[(Scene::kSide - 1) * Scene::kSide + c] = 3;
    RasterSpec spec = scene.spec();
    spec.type = GDT_Byte;
    writeRaster(path("scl.tif"), spec, scl);
    toJp2(path("scl.tif"), (r20 / "T33UUU_20230615T101031_SCL_20m.jp2").string());
    return safe.string();
  }
};

// A band number that the stack's descriptions say is another band is refused, with the right
// band named; the right number, or none, works.
TEST_F(CccTaskMap, ABandNumberThatTheDescriptionsContradictIsRefused) {
  RasterSpec spec;
  spec.bands = 3;
  std::vector<double> values;
  for (int b = 0; b < 3; ++b) values.insert(values.end(), 100, 1000.0 + 1000.0 * b);
  const std::string stack = path("three.tif");
  writeRaster(stack, spec, values);
  setDescriptions(stack, {"B04", "B05", "B8A"});
  geo::TaskMapOptions o;
  o.index = geo::ChlorophyllIndex::CIRedEdge;
  o.input = stack;
  o.quantiles = true;
  o.cell_size = 20;
  o.b5 = {stack, 1};  // B04
  o.b8a = {stack, 3};
  const std::string message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--b5: band 1 of " + stack + " is described as B04, not B05"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("B05 is band 2"), std::string::npos) << message;
  o.b5 = {stack, 2};
  EXPECT_NO_THROW(geo::buildTaskMap(o));
  o.b5 = {};
  o.b8a = {};
  EXPECT_NO_THROW(geo::buildTaskMap(o));  // both from the descriptions
}

// Band files named the BigEarthNet / SAFE way: one named for another band than its option's is
// refused; the right one, or a name that says no band, works.
TEST_F(CccTaskMap, ABandFileNamedForAnotherBandIsRefused) {
  RasterSpec spec;
  std::vector<double> red(100, 500.0), edge(100, 2000.0), nir(100, 5000.0);
  const std::string b04 = path("S2B_patch_B04.tif"), b05 = path("S2B_patch_B05.tif");
  const std::string b8a = path("S2B_patch_B8A.tif"), plain = path("rededge.tif");
  const std::string unnamed_red = path("band_a.tif");
  writeRaster(b04, spec, red);
  writeRaster(b05, spec, edge);
  writeRaster(b8a, spec, nir);
  writeRaster(plain, spec, edge);
  writeRaster(unnamed_red, spec, red);
  geo::TaskMapOptions o;
  o.index = geo::ChlorophyllIndex::CIRedEdge;
  o.quantiles = true;
  o.cell_size = 20;
  o.b5 = {b04, 1};
  o.b8a = {b8a, 1};
  const std::string message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_EQ(message, "--b5 " + b04 + ": the file is named for B04, not B05; give the B05 file");
  o.b5 = {b05, 1};
  EXPECT_NO_THROW(geo::buildTaskMap(o));
  o.b5 = {plain, 1};
  const grid::TaskMap right = geo::buildTaskMap(o);
  EXPECT_EQ(right.metadata().count("warning"), 0u);
  // Red under a name that says nothing: CIred-edge 9, far above a crop's, is warned about.
  o.b5 = {unnamed_red, 1};
  const grid::TaskMap mixed = geo::buildTaskMap(o);
  ASSERT_EQ(mixed.metadata().count("warning"), 1u);
  EXPECT_NE(mixed.metadata().at("warning").find("check that --b5 is the red-edge band B05"),
            std::string::npos)
      << mixed.metadata().at("warning");
}

TEST(BandFileNames, NameTheirBandWhenThereIsOne) {
  EXPECT_EQ(geo::bandNamedInFileName("/p/S2A_MSIL2A_20170617T113321_36_85_B8A.tif"), "B8A");
  EXPECT_EQ(geo::bandNamedInFileName("T33UUU_20230615T101031_B05_20m.jp2"), "B05");
  EXPECT_EQ(geo::bandNamedInFileName("T33UUU_20230615T101031_SCL_20m.jp2"), "SCL");
  EXPECT_EQ(geo::bandNamedInFileName("stack_B04_B05_B8A.tif"), "");  // several: a stack
  EXPECT_EQ(geo::bandNamedInFileName("rededge.tif"), "");
  EXPECT_EQ(geo::bandNamedInFileName("XB05.tif"), "");  // inside a word
  EXPECT_EQ(geo::bandNamedInFileName("patch_b8a.TIF"), "B8A");  // any case
}

// SL2P is for L2A: the names that say Level-1C are recognised (and --index ccc warns of them),
// L2A's are not.
TEST(BandFileNames, LevelOneCNamesAreRecognised) {
  EXPECT_NE(geo::levelOneCEvidence("/d/T33UUU_20170216T102101_B05.jp2"), "");
  EXPECT_NE(
      geo::levelOneCEvidence("/d/S2A_MSIL1C_20170216T102101_N0204_R065_T33UUU.SAFE/x/B05.jp2"), "");
  EXPECT_EQ(geo::levelOneCEvidence("/d/T33UUU_20230615T101031_B05_20m.jp2"), "");
  EXPECT_EQ(geo::levelOneCEvidence("/p/S2A_MSIL2A_20170617T113321_36_85_B05.tif"), "");
  EXPECT_EQ(geo::levelOneCEvidence("stack20m.tif"), "");
}

// A BigEarthNet patch is a folder of one file per band: as INPUT, each band comes from the file
// named for it; a band with no file is named in the error.
TEST_F(CccTaskMap, AFolderOfBandFilesGivesTheBandsByTheirNames) {
  RasterSpec spec;
  std::vector<double> edge, nir;
  for (int i = 0; i < 100; ++i) edge.push_back(1000.0 + i), nir.push_back(4000.0 + 20.0 * i);
  const fs::path folder = path("patch");
  fs::create_directory(folder);
  writeRaster((folder / "S2B_patch_B05.tif").string(), spec, edge);
  writeRaster((folder / "S2B_patch_B8A.tif").string(), spec, nir);
  geo::TaskMapOptions o;
  o.index = geo::ChlorophyllIndex::CIRedEdge;
  o.quantiles = true;
  o.cell_size = 20;
  o.input = folder.string();
  geo::TaskMapOptions by_file = o;
  by_file.input.clear();
  by_file.b5 = {(folder / "S2B_patch_B05.tif").string(), 1};
  by_file.b8a = {(folder / "S2B_patch_B8A.tif").string(), 1};
  const grid::TaskMap from_folder = geo::buildTaskMap(o);
  const grid::TaskMap from_files = geo::buildTaskMap(by_file);
  EXPECT_EQ(grid::taskMapChecksum(from_folder), grid::taskMapChecksum(from_files));
  EXPECT_GE(from_folder.taskCellCount(), 99);  // all but the home base
  // Two files of a band the index does not use are no matter; two of one it needs are.
  writeRaster((folder / "S2B_patch_B01.tif").string(), spec, edge);
  writeRaster((folder / "S2B_other_B01.tif").string(), spec, edge);
  EXPECT_NO_THROW(geo::buildTaskMap(o));
  writeRaster((folder / "S2B_other_B05.tif").string(), spec, edge);
  EXPECT_NE(messageOf([&] { geo::buildTaskMap(o); }).find(": two files for B05"),
            std::string::npos);
  fs::remove(folder / "S2B_other_B05.tif");
  fs::remove(folder / "S2B_patch_B8A.tif");
  EXPECT_EQ(messageOf([&] { geo::buildTaskMap(o); }),
            folder.string() +
                ": no file in the folder is named for B8A (such as ..._B8A.tif); give --b8a FILE");
}

TEST_F(CccTaskMap, StackPixelsAreTheNetworksOwnAndInvalidOnesAreCounted) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string stack = writeStack(scene);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(sl2p, geo::Satellite::S2B);
  const geo::CccRaster ccc = geo::computeCccRaster(cccOptions(scene, stack), nullptr, {});
  ASSERT_EQ(ccc.values.size(), 400u);
  int valid = 0, domain = 0;
  for (int p = 0; p < 400; ++p) {
    const double want = scene.expected(net, p);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(ccc.values[p])) << p;
      if (!scene.nodata(p)) ++domain;
      continue;
    }
    ++valid;
    EXPECT_NEAR(ccc.values[p], want, 0.05) << p;
  }
  EXPECT_GE(domain, 20);  // the cloud column at least
  EXPECT_EQ(ccc.counts[geo::Sl2pStatus::Valid], valid);
  int nodata = 0;
  for (int p = 0; p < 400; ++p) nodata += scene.nodata(p);
  EXPECT_EQ(ccc.counts[geo::Sl2pStatus::NoData], nodata);
  EXPECT_EQ(ccc.counts[geo::Sl2pStatus::OutOfRange] + ccc.counts[geo::Sl2pStatus::OutsideHull] +
                ccc.counts[geo::Sl2pStatus::OutputTooLow] +
                ccc.counts[geo::Sl2pStatus::OutputTooHigh],
            domain);
  EXPECT_EQ(ccc.metadata.at("ccc_invalid_pixels"), std::to_string(400 - valid));
  EXPECT_NEAR(std::stod(ccc.metadata.at("ccc_invalid_share")), (400.0 - valid) / 400, 1e-6);
  EXPECT_GE(ccc.min, 0);
  EXPECT_LE(ccc.max, 600);
}

TEST_F(CccTaskMap, KeepModeKeepsOutOfDomainValuesAndStillCountsThem) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string stack = writeStack(scene);
  geo::TaskMapOptions o = cccOptions(scene, stack);
  const geo::CccRaster strict = geo::computeCccRaster(o, nullptr, {});
  o.ccc_keep_out_of_domain = true;
  const geo::CccRaster kept = geo::computeCccRaster(o, nullptr, {});
  // The same statuses; out-of-domain pixels now have the network's (clamped) output.
  EXPECT_EQ(kept.counts.by_status, strict.counts.by_status);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(sl2p, geo::Satellite::S2B);
  int flagged = 0;
  for (int p = 0; p < 400; ++p) {
    if (scene.nodata(p)) {
      EXPECT_TRUE(std::isnan(kept.values[p])) << p;
      continue;
    }
    double in[11];
    for (int b = 0; b < 8; ++b) in[b] = scene.reflectance[b][p];
    in[8] = std::cos(scene.angles.view_zenith * kDeg);
    in[9] = std::cos(scene.angles.sun_zenith * kDeg);
    in[10] = std::cos((scene.angles.sun_azimuth - scene.angles.view_azimuth) * kDeg);
    geo::Sl2pStatus status;
    net.evaluate(in, &status);
    const double output = net.evaluate(in, nullptr, geo::Sl2pNetwork::Checks::OutputOnly);
    if (status == geo::Sl2pStatus::OutOfRange || status == geo::Sl2pStatus::OutsideHull) {
      ++flagged;
      EXPECT_TRUE(std::isnan(strict.values[p])) << p;
      if (std::isnan(output)) {
        EXPECT_TRUE(std::isnan(kept.values[p])) << p;
      } else {
        EXPECT_NEAR(kept.values[p], output, 0.05) << p;
      }
    }
  }
  EXPECT_GT(flagged, 20);
  EXPECT_EQ(std::stoll(strict.metadata.at("ccc_invalid_pixels")) -
                std::stoll(kept.metadata.at("ccc_invalid_pixels")),
            std::stoll(kept.metadata.at("ccc_kept_out_of_domain")));
  EXPECT_EQ(strict.metadata.at("ccc_kept_out_of_domain"), "0");
  // The causes of an invalid pixel add up to the invalid ones: a kept pixel is none.
  for (const auto* md : {&strict.metadata, &kept.metadata}) {
    long long causes = 0;
    for (const char* cause : {"out_of_range", "outside_hull", "output_too_low", "output_too_high",
                              "cloud_shadow", "nodata"}) {
      causes += std::stoll(md->at(std::string("ccc_invalid_") + cause));
    }
    EXPECT_EQ(causes, std::stoll(md->at("ccc_invalid_pixels")));
  }
  EXPECT_EQ(kept.metadata.at("ccc_invalid_outside_hull"), "0");
}

TEST_F(CccTaskMap, WithAnAoiOnlyTheFieldsPixelsAreCounted) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string stack = writeStack(scene);
  // The left half of the scene: columns 0-9 (pixel centres inside).
  writeFile(path("aoi.geojson"), geoJson({polygonJson(400000, 5799600, 400200, 5800000)}, 32633));
  geo::TaskMapOptions o = cccOptions(scene, stack);
  o.aoi = path("aoi.geojson");
  const grid::TaskMap map = geo::buildTaskMap(o);
  const auto& meta = map.metadata();
  EXPECT_EQ(meta.at("ccc_pixels"), "200");
  EXPECT_EQ(meta.at("ccc_pixels_counted"), "inside the AOI");
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(sl2p, geo::Satellite::S2B);
  int invalid = 0;
  for (int p = 0; p < 400; ++p) {
    if (p % Scene::kSide < 10) invalid += std::isnan(scene.expected(net, p));
  }
  EXPECT_EQ(meta.at("ccc_invalid_pixels"), std::to_string(invalid));
}

TEST_F(CccTaskMap, TaskMapUsesQuantilesByDefaultAndRecordsTheCounts) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string stack = writeStack(scene);
  geo::TaskMapOptions o = cccOptions(scene, stack);
  const grid::TaskMap map = geo::buildTaskMap(o);
  const auto& meta = map.metadata();
  EXPECT_NE(meta.at("threshold_method").find("quantiles"), std::string::npos);
  EXPECT_NE(meta.at("value").find("ug/cm^2"), std::string::npos);
  EXPECT_EQ(meta.at("satellite"), "S2B");
  EXPECT_EQ(meta.at("satellite_source"), "--satellite");
  EXPECT_EQ(meta.at("source_b3"), fs::absolute(stack).lexically_normal().string());
  EXPECT_EQ(meta.at("source_b12_band"), "8");
  EXPECT_EQ(meta.at("ccc_pixels"), "400");
  // 20 m cells on the 20 m pixels: every valid pixel is a task cell (no --floor), the others
  // are not (the home base is one of them).
  const grid::ClassCounts counts = map.counts();
  EXPECT_EQ(counts.task(), std::stoi(meta.at("ccc_valid_pixels")));
  // The boundaries are CCC values within the network's range.
  const std::string t = meta.at("thresholds");
  const double first = std::stod(t.substr(t.find(',') + 1));
  EXPECT_GT(first, 0);
  EXPECT_LT(first, 600);

  // Fixed thresholds in ug/cm^2 are taken as given.
  o.thresholds = {0, 100, 230, std::numeric_limits<double>::infinity()};
  const grid::TaskMap fixed = geo::buildTaskMap(o);
  EXPECT_EQ(fixed.metadata().at("threshold_method"), "given (--thresholds)");
}

TEST_F(CccTaskMap, SafeFolderGivesScalingAnglesSatelliteAndCloudMaskFromItsMetadata) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string safe = writeSafe(scene);
  geo::TaskMapOptions o;
  o.index = geo::ChlorophyllIndex::CCC;
  o.input = safe;
  o.sl2p_dir = sl2p;
  const geo::CccRaster ccc = geo::computeCccRaster(o, nullptr, {});
  EXPECT_EQ(ccc.metadata.at("satellite"), "S2B");
  EXPECT_NE(ccc.metadata.at("satellite_source").find("MTD_MSIL2A.xml"), std::string::npos);
  EXPECT_NE(ccc.metadata.at("angles_source").find("MTD_TL.xml"), std::string::npos);
  EXPECT_EQ(ccc.metadata.at("view_zenith_deg"), "6");
  EXPECT_NEAR(std::stod(ccc.metadata.at("view_azimuth_deg")), 110, 1e-9);
  EXPECT_EQ(ccc.metadata.at("processing_baseline"), "05.09");
  EXPECT_NE(ccc.metadata.at("reflectance_scaling").find("B03 x 0.0001 + -0.1"), std::string::npos)
      << ccc.metadata.at("reflectance_scaling");
  // Row 19 is cloud shadow in the SCL band: masked and counted as such.
  EXPECT_EQ(ccc.cloud_masked, Scene::kSide);
  EXPECT_EQ(ccc.metadata.at("ccc_invalid_cloud_shadow"), "20");
  // With BOA_ADD_OFFSET applied, every other pixel is what the network gives for the scene.
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(sl2p, geo::Satellite::S2B);
  for (int p = 0; p < (Scene::kSide - 1) * Scene::kSide; ++p) {
    const double want = scene.expected(net, p);
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(ccc.values[p])) << p;
    } else {
      EXPECT_NEAR(ccc.values[p], want, 0.05) << p;
    }
  }
  for (int p = (Scene::kSide - 1) * Scene::kSide; p < Scene::kSide * Scene::kSide; ++p) {
    EXPECT_TRUE(std::isnan(ccc.values[p])) << p;
  }

  // One band file of the product finds the same metadata (its folders above it).
  const std::string b5 = ccc.sources[2].second.path;
  EXPECT_NE(b5.find("_B05_20m.jp2"), std::string::npos);
  geo::TaskMapOptions files;
  files.index = geo::ChlorophyllIndex::CCC;
  files.sl2p_dir = sl2p;
  geo::BandSource* all[8] = {&files.b3, &files.b4,  &files.b5,  &files.b6,
                             &files.b7, &files.b8a, &files.b11, &files.b12};
  for (int b = 0; b < 8; ++b) *all[b] = ccc.sources[b].second;
  const geo::CccRaster from_files = geo::computeCccRaster(files, nullptr, {});
  EXPECT_EQ(from_files.metadata.at("satellite"), "S2B");
  EXPECT_EQ(from_files.cloud_masked, 0);  // no --scl given
  for (int p = 0; p < (Scene::kSide - 1) * Scene::kSide; ++p) {
    if (std::isnan(ccc.values[p])) continue;
    EXPECT_FLOAT_EQ(from_files.values[p], ccc.values[p]) << p;
  }
}

TEST_F(CccTaskMap, TenMetreBandsAreAveragedOntoTheTwentyMetreGrid) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  geo::TaskMapOptions o = cccOptions(scene, "");
  geo::BandSource* all[8] = {&o.b3, &o.b4, &o.b5, &o.b6, &o.b7, &o.b8a, &o.b11, &o.b12};
  for (int b = 0; b < 8; ++b) {
    const std::string file = path(std::string(kNames[b]) + ".tif");
    if (b < 2) {
      // B3 and B4 at 10 m: each 20 m pixel's value in its four 10 m pixels, two of them off by
      // +-1 DN so only the mean is right.
      RasterSpec spec = scene.spec();
      spec.cols = spec.rows = 2 * Scene::kSide;
      spec.transform[1] = 10, spec.transform[5] = -10;
      const auto dn = scene.dn(b, 0);
      std::vector<double> fine(spec.cols * spec.rows);
      for (int r = 0; r < spec.rows; ++r) {
        for (int c = 0; c < spec.cols; ++c) {
          const double v = dn[(r / 2) * Scene::kSide + c / 2];
          fine[r * spec.cols + c] = v == 0 ? 0 : v + (r % 2 == 0 ? (c % 2 ? 1 : -1) : 0);
        }
      }
      writeRaster(file, spec, fine);
    } else {
      writeRaster(file, scene.spec(), scene.dn(b, 0));
    }
    *all[b] = {file, 1};
  }
  const geo::CccRaster ccc = geo::computeCccRaster(o, nullptr, {});
  ASSERT_EQ(ccc.values.size(), 400u);
  const geo::Sl2pNetwork net = geo::Sl2pNetwork::load(sl2p, geo::Satellite::S2B);
  for (int p = 0; p < 400; ++p) {
    const double want = scene.expected(net, p);
    if (std::isnan(want)) continue;
    EXPECT_NEAR(ccc.values[p], want, 0.05) << p;
  }

  // A band on another grid (shifted by 5 m) is refused by name.
  RasterSpec shifted = scene.spec();
  shifted.transform[0] += 5;
  writeRaster(path("B11_shifted.tif"), shifted, scene.dn(6, 0));
  o.b11 = {path("B11_shifted.tif"), 1};
  const std::string message = messageOf([&] { geo::computeCccRaster(o, nullptr, {}); });
  EXPECT_NE(message.find("--b11 " + path("B11_shifted.tif") + ": its pixel grid does not line up"),
            std::string::npos)
      << message;
}

TEST_F(CccTaskMap, MissingAnglesBandsAndSatelliteAreNamed) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const Scene scene(sl2p);
  const std::string stack = writeStack(scene);
  geo::TaskMapOptions o = cccOptions(scene, stack);
  o.sun_azimuth.reset();
  o.view_zenith.reset();
  std::string message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("give --sun-azimuth, --view-zenith"), std::string::npos) << message;

  o = cccOptions(scene, stack);
  o.satellite.reset();
  message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--satellite S2A or S2B"), std::string::npos) << message;

  o = cccOptions(scene, "");
  o.b3 = {stack, 1};
  message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--b4 --b5 --b6 --b7 --b8a --b11 --b12 are missing"), std::string::npos)
      << message;

  o = cccOptions(scene, stack);
  o.sl2p_dir = dir_.string();
  message = messageOf([&] { geo::buildTaskMap(o); });
  EXPECT_NE(message.find("--sl2p " + dir_.string() + ": no S2B/LAI_Cab coefficients"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace hcpp::testing

namespace hcpp::testing {
namespace {

// The five BigEarthNet L2A patches (../shared/realdata): they have no angle metadata, so the
// sun angles are those bench-ccc.sh computes from each product's time and place, the view
// angles a near-nadir assumption.
TEST(CccRealData, BigEarthNetPatchesGiveCccInTheNetworksRangeAndLevelsLikeCiRedEdge) {
  const std::string sl2p = sl2pDir();
  SKIP_WITHOUT_SL2P(sl2p);
  const std::string root = realDataDir();
  if (root.empty()) GTEST_SKIP() << "real Sentinel-2 data not found at ../shared/realdata/";
  struct Patch {
    const char* name;
    double sun_zenith, sun_azimuth;
  };
  const Patch patches[] = {{"S2A_MSIL2A_20170617T113321_36_85", 30.77, 154.92},
                           {"S2B_MSIL2A_20170914T093029_32_39", 42.98, 158.00},
                           {"S2B_MSIL2A_20180421T114349_41_4", 42.44, 164.66},
                           {"S2B_MSIL2A_20180421T114349_47_56", 41.89, 164.61},
                           {"S2B_MSIL2A_20180502T093039_43_14", 31.64, 151.75}};
  for (const Patch& p : patches) {
    const std::string stack =
        root + "/bigearthnet_s2l2a_farmland/" + p.name + "_DERIVED_stack20m_B02-B12.tif";
    geo::TaskMapOptions o;
    o.index = geo::ChlorophyllIndex::CCC;
    o.input = stack;  // bands by their descriptions
    o.sl2p_dir = sl2p;
    o.sun_zenith = p.sun_zenith;
    o.sun_azimuth = p.sun_azimuth;
    o.view_zenith = 5;
    o.view_azimuth = 105;
    o.cell_size = 20;
    const grid::TaskMap ccc = geo::buildTaskMap(o);
    const auto& meta = ccc.metadata();
    EXPECT_EQ(meta.at("satellite"), std::string(p.name).substr(0, 3)) << p.name;
    EXPECT_EQ(meta.at("ccc_pixels"), "3600") << p.name;
    EXPECT_GE(std::stod(meta.at("ccc_min")), 0.0) << p.name;
    EXPECT_LE(std::stod(meta.at("ccc_max")), 600.0) << p.name;
    const double invalid = std::stod(meta.at("ccc_invalid_share"));
    EXPECT_GT(invalid, 0.0) << p.name;  // some pixels leave the domain in every patch
    EXPECT_LT(invalid, 0.7) << p.name;

    geo::TaskMapOptions c;
    c.index = geo::ChlorophyllIndex::CIRedEdge;
    c.b5 = {stack, 4};
    c.b8a = {stack, 8};
    c.quantiles = true;
    c.cell_size = 20;
    const grid::TaskMap cire = geo::buildTaskMap(c);
    // Cells where both maps have a level: at most one level apart for most of them (CCC and
    // CIred-edge both follow canopy chlorophyll; bench-ccc.sh measures 89-100 %).
    int both = 0, near = 0;
    for (int r = 0; r < ccc.rows(); ++r) {
      for (int col = 0; col < ccc.cols(); ++col) {
        const grid::PointXY xy = ccc.geo().cellCenter({r, col});
        const grid::Cell other = cire.geo().cellAt(xy);
        if (!cire.inBounds(other)) continue;
        const grid::CellClass a = ccc.at({r, col}), b = cire.at(other);
        if (!a.isTask() || !b.isTask()) continue;
        ++both;
        near += std::abs(a.level - b.level) <= 1;
      }
    }
    EXPECT_GT(both, 900) << p.name;
    EXPECT_GE(near, both * 85 / 100) << p.name << ": " << near << " of " << both;
  }
}

}  // namespace
}  // namespace hcpp::testing
