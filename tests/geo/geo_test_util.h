#pragma once
// Synthetic rasters and vector files for the geo and taskmap CLI tests, written with GDAL so the
// tests control every pixel. Shared by tests/geo/ and tests/cli/taskmap_cli_test.cpp.
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../scratch_dir.h"
#include "grid/errors.h"

namespace hcpp::testing {

struct RasterSpec {
  int cols = 10;
  int rows = 10;
  double transform[6] = {500000, 20, 0, 4800000, 0, -20};
  std::string crs = "EPSG:32651";  // empty: no CRS and no geotransform
  GDALDataType type = GDT_Float32;
  bool has_nodata = false;
  double nodata = 0;
  int bands = 1;
};

// Writes `values` (row-major, one block per band) to a GeoTIFF.
inline void writeRaster(const std::string& path, const RasterSpec& spec,
                        const std::vector<double>& values) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds =
      driver->Create(path.c_str(), spec.cols, spec.rows, spec.bands, spec.type, nullptr);
  ASSERT_NE(ds, nullptr) << path;
  if (!spec.crs.empty()) {
    ds->SetGeoTransform(const_cast<double*>(spec.transform));
    OGRSpatialReference srs;
    srs.SetFromUserInput(spec.crs.c_str());
    ds->SetSpatialRef(&srs);
  }
  const std::size_t per_band = static_cast<std::size_t>(spec.cols) * spec.rows;
  ASSERT_EQ(values.size(), per_band * spec.bands);
  for (int b = 1; b <= spec.bands; ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b);
    if (spec.has_nodata) band->SetNoDataValue(spec.nodata);
    std::vector<double> block(values.begin() + per_band * (b - 1), values.begin() + per_band * b);
    ASSERT_EQ(band->RasterIO(GF_Write, 0, 0, spec.cols, spec.rows, block.data(), spec.cols,
                             spec.rows, GDT_Float64, 0, 0),
              CE_None);
  }
  GDALClose(ds);
}

inline void writeFile(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

// A GeoJSON FeatureCollection of the given geometries (GeoJSON geometry objects as text), in
// `crs` (an EPSG code such as 32651; 0 for plain WGS84 longitude/latitude).
inline std::string geoJson(const std::vector<std::string>& geometries, int epsg = 0) {
  std::string out = "{\"type\":\"FeatureCollection\",";
  if (epsg != 0) {
    out += "\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\"urn:ogc:def:crs:EPSG::" +
           std::to_string(epsg) + "\"}},";
  }
  out += "\"features\":[";
  for (std::size_t i = 0; i < geometries.size(); ++i) {
    out += std::string(i ? "," : "") +
           "{\"type\":\"Feature\",\"properties\":{},\"geometry\":" + geometries[i] + "}";
  }
  return out + "]}";
}

inline std::string num(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

inline std::string polygonJson(double x0, double y0, double x1, double y1) {
  return "{\"type\":\"Polygon\",\"coordinates\":[[[" + num(x0) + "," + num(y0) + "],[" + num(x1) +
         "," + num(y0) + "],[" + num(x1) + "," + num(y1) + "],[" + num(x0) + "," + num(y1) + "],[" +
         num(x0) + "," + num(y0) + "]]]}";
}

inline std::string pointJson(double x, double y) {
  return "{\"type\":\"Point\",\"coordinates\":[" + num(x) + "," + num(y) + "]}";
}

inline std::string lineJson(double x0, double y0, double x1, double y1) {
  return "{\"type\":\"LineString\",\"coordinates\":[[" + num(x0) + "," + num(y0) + "],[" + num(x1) +
         "," + num(y1) + "]]}";
}

// The four sides of the rectangle with corners (x0, y0) and (x1, y1), each a LineString: a ring
// of obstacles when burnt.
inline std::vector<std::string> rectangleSides(double x0, double y0, double x1, double y1) {
  return {lineJson(x0, y0, x1, y0), lineJson(x0, y1, x1, y1), lineJson(x0, y0, x0, y1),
          lineJson(x1, y0, x1, y1)};
}

// UTM 51N (EPSG:32651) -> WGS84 lon/lat, for placing stations given in degrees.
inline std::pair<double, double> utm51ToLonLat(double x, double y) {
  OGRSpatialReference utm, wgs;
  utm.importFromEPSG(32651);
  wgs.SetWellKnownGeogCS("WGS84");
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformation* t = OGRCreateCoordinateTransformation(&utm, &wgs);
  t->Transform(1, &x, &y);
  OGRCoordinateTransformation::DestroyCT(t);
  return {x, y};
}

// The real Sentinel-2 folder, ../shared/realdata/ next to the project; empty when absent.
inline std::string realDataDir() {
  const std::filesystem::path dir =
      std::filesystem::path(HCPP_SOURCE_DIR).parent_path() / "shared" / "realdata";
  return std::filesystem::is_directory(dir) ? dir.string() : "";
}

// A fresh folder per test (scratch_dir.h).
using GeoTempDir = ScratchDirTest;

// The what() of the InputError `f` throws, "" when it throws none.
inline std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace hcpp::testing
