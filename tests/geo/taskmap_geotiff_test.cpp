// grid/taskmap_geotiff: a task map written as GeoTIFF reads back as the same TaskMap.
#include <gtest/gtest.h>

#include <regex>

#include "geo/taskmap_builder.h"
#include "geo_test_util.h"
#include "grid/errors.h"
#include "grid/geo_ref.h"
#include "grid/route.h"
#include "grid/taskmap_geotiff.h"

namespace hcpp::testing {
namespace {

class TaskMapGeoTiff : public GeoTempDir {};

grid::TaskMap handMadeMap() {
  grid::TaskMap map(4, 6, 4);
  map.set({0, 1}, grid::CellClass::priority(1));
  map.set({1, 2}, grid::CellClass::priority(2));
  map.set({2, 3}, grid::CellClass::priority(3));  // level 4 declared but unused
  map.set({3, 5}, grid::CellClass::obstacle());
  map.addStation({3, 0});
  map.addStation({0, 5});
  map.setStart({0, 5});
  map.geo().crs_definition = "EPSG:32651";
  map.geo().crs_wkt = grid::crsToWkt("EPSG:32651", "test");
  map.geo().origin_x = 691540.25;
  map.geo().origin_y = 4854480.5;
  map.geo().cell_size = 20;
  map.metadata()["thresholds"] = "100000,230000,410000,inf";
  map.metadata()["source"] = "/data/ccc file.tif";
  map.metadata()["note"] = "a=b; c";
  return map;
}

TEST_F(TaskMapGeoTiff, RoundTripGivesTheSameTaskMapAndMetadata) {
  const grid::TaskMap map = handMadeMap();
  grid::writeTaskMapGeoTiff(path("map.tif"), map);
  const grid::TaskMap back = grid::readTaskMapGeoTiff(path("map.tif"));
  EXPECT_EQ(back, map);
  EXPECT_EQ(back.levels(), 4);
  EXPECT_EQ(back.stations(), map.stations());  // order kept: the first is the default start
  EXPECT_EQ(back.start(), (grid::Cell{0, 5}));
  EXPECT_EQ(back.metadata(), map.metadata());
  EXPECT_EQ(back.geo().crs_definition, "EPSG:32651");
  EXPECT_EQ(grid::taskMapChecksum(back), grid::taskMapChecksum(map));
}

TEST_F(TaskMapGeoTiff, FileHoldsClassCodesAndAColourTable) {
  grid::writeTaskMapGeoTiff(path("map.tif"), handMadeMap());
  GDALDataset* ds = GDALDataset::Open(path("map.tif").c_str(), GDAL_OF_RASTER);
  ASSERT_NE(ds, nullptr);
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Byte);
  std::vector<std::uint8_t> codes(24);
  ASSERT_EQ(band->RasterIO(GF_Read, 0, 0, 6, 4, codes.data(), 6, 4, GDT_Byte, 0, 0), CE_None);
  EXPECT_EQ(codes[1], 1);
  EXPECT_EQ(codes[3 * 6 + 5], grid::kTiffObstacle);
  EXPECT_EQ(codes[3 * 6 + 0], grid::kTiffStation);
  EXPECT_EQ(codes[0 * 6 + 5], grid::kTiffStartStation);
  ASSERT_NE(band->GetColorTable(), nullptr);
  const GDALColorEntry* obstacle = band->GetColorTable()->GetColorEntry(grid::kTiffObstacle);
  EXPECT_EQ(obstacle->c3, 0x6b);  // dark blue
  EXPECT_STREQ(band->GetMetadataItem("CLASS_255"), "obstacle");
  EXPECT_STREQ(ds->GetMetadataItem("HCPP_SCHEMA"), "hcpp-taskmap");
  double transform[6];
  ds->GetGeoTransform(transform);
  EXPECT_EQ(transform[0], 691540.25);
  EXPECT_EQ(transform[1], 20);
  GDALClose(ds);
}

TEST_F(TaskMapGeoTiff, BuiltMapRoundTrips) {
  RasterSpec spec;
  std::vector<double> values;
  for (int i = 0; i < 100; ++i) values.push_back(50000.0 + 5000.0 * i);
  writeRaster(path("ccc.tif"), spec, values);
  geo::TaskMapOptions o;
  o.input = path("ccc.tif");
  const grid::TaskMap map = geo::buildTaskMap(o);
  grid::writeTaskMapGeoTiff(path("out.tif"), map);
  const grid::TaskMap back = grid::readTaskMapGeoTiff(path("out.tif"));
  EXPECT_EQ(back, map);
  EXPECT_EQ(back.metadata(), map.metadata());
}

TEST_F(TaskMapGeoTiff, QmlListsEveryClassWithItsColour) {
  const std::string qml = grid::taskMapQml(handMadeMap());
  EXPECT_NE(qml.find("type=\"paletted\""), std::string::npos);
  EXPECT_NE(qml.find("value=\"4\" color=\"#c6dbef\" alpha=\"255\" label=\"priority IV\""),
            std::string::npos)
      << qml;
  EXPECT_NE(qml.find("label=\"obstacle\""), std::string::npos);
  EXPECT_EQ(qml.find("priority V\""), std::string::npos);
  // Only the non-task class is transparent, so a basemap shows through around the field.
  const std::regex entry("<paletteEntry value=\"(\\d+)\"[^>]* alpha=\"(\\d+)\"");
  int entries = 0;
  for (std::sregex_iterator it(qml.begin(), qml.end(), entry), end; it != end; ++it, ++entries) {
    EXPECT_EQ((*it)[2].str(), (*it)[1].str() == "0" ? "0" : "255") << (*it)[0].str();
  }
  EXPECT_EQ(entries, 1 + handMadeMap().levels() + 4);
  EXPECT_EQ(grid::qmlPathFor("/a/b/field.tif"), "/a/b/field.qml");
}

TEST_F(TaskMapGeoTiff, RasterThatIsNotATaskMapIsRefused) {
  RasterSpec spec;  // Float32 CCC
  writeRaster(path("ccc.tif"), spec, std::vector<double>(100, 1.0));
  try {
    grid::readTaskMapGeoTiff(path("ccc.tif"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a task-map GeoTIFF"), std::string::npos);
  }
  spec.type = GDT_Byte;
  writeRaster(path("codes.tif"), spec, std::vector<double>(100, 7.0));  // 7 is no class
  EXPECT_THROW(grid::readTaskMapGeoTiff(path("codes.tif")), InputError);
  EXPECT_THROW(grid::readTaskMapGeoTiff(path("missing.tif")), InputError);
}

TEST_F(TaskMapGeoTiff, ForeignByteGeoTiffWithCodesReads) {
  // Made in a GIS: codes only, no hcpp metadata; the start is code 251.
  RasterSpec spec;
  spec.type = GDT_Byte;
  std::vector<double> codes(100, 1.0);
  codes[0] = 251;
  codes[5] = 250;
  codes[9] = 255;
  writeRaster(path("gis.tif"), spec, codes);
  const grid::TaskMap map = grid::readTaskMapGeoTiff(path("gis.tif"));
  EXPECT_EQ(map.levels(), 1);
  EXPECT_EQ(map.start(), (grid::Cell{0, 0}));
  EXPECT_EQ(map.stations(), (std::vector<grid::Cell>{{0, 5}}));
  EXPECT_TRUE(map.isObstacle({0, 9}));
  EXPECT_EQ(map.taskCellCount(), 97);
}

// Fuzzing finding: the reader allocated whatever size the header declared (2.5 GB here, from a
// file of a few hundred KB) before checking anything; past 10^8 cells it is refused instead.
TEST_F(TaskMapGeoTiff, HeaderDeclaringAHugeGridIsRefusedWithoutAllocatingIt) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(gtiff, nullptr);
  const char* options[] = {"SPARSE_OK=TRUE", "TILED=YES", nullptr};
  GDALDataset* ds = gtiff->Create(path("huge.tif").c_str(), 50000, 50000, 1, GDT_Byte,
                                  const_cast<char**>(options));
  ASSERT_NE(ds, nullptr);
  double transform[6] = {500000, 10, 0, 4800000, 0, -10};
  ds->SetGeoTransform(transform);
  OGRSpatialReference srs;
  srs.importFromEPSG(32651);
  ds->SetSpatialRef(&srs);
  GDALClose(ds);
  try {
    grid::readTaskMapGeoTiff(path("huge.tif"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("50000 x 50000 cells is more than a task map may have"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hcpp::testing
