// Generates sample_data/: a synthetic but realistic canopy-chlorophyll (CCC) raster of farmland
// in the paper's Changchun study area, and the vector layers a user would bring with it.
//
//   hcpp_make_sample_data OUT_DIR [SEED]        (scripts/make-sample-data.sh calls it)
//   hcpp_make_sample_data --bench-raster FILE N  (an N x N Float32 EPSG:4326 CCC raster for
//                                                scripts/bench-taskmap.sh, ~20 m pixels)
//
// Everything derives from SEED through std::mt19937 (whose output the C++ standard fixes), and
// only integer draws are used, so the files are the same on every machine. See
// sample_data/README.md for what the files contain.
#include <gdal_priv.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

// The raster: EPSG:4326, 0.00025 deg x 0.00018 deg pixels, about 20.1 m x 20.0 m at 43.8 N.
constexpr double kWest = 125.3800;
constexpr double kNorth = 43.8200;
constexpr double kPixelLon = 0.00025;
constexpr double kPixelLat = 0.00018;
constexpr int kCols = 160;  // 3.2 km
constexpr int kRows = 120;  // 2.4 km
constexpr float kNoData = -9999.0f;

// Uniform in [0, 1) from the generator's raw 32-bit output (distributions are not portable).
double uniform(std::mt19937& rng) {
  return rng() / 4294967296.0;
}

struct Field {
  double col0, row0, col1, row1;  // pixel rectangle
  double base;                    // mean CCC
};

// Smooth in-field variation: a few seeded sine waves, about +-1 at most.
struct Waves {
  double kx[4], ky[4], phase[4];
  explicit Waves(std::mt19937& rng) {
    for (int i = 0; i < 4; ++i) {
      kx[i] = (uniform(rng) - 0.5) * 0.25;
      ky[i] = (uniform(rng) - 0.5) * 0.25;
      phase[i] = uniform(rng) * 6.283185307;
    }
  }
  double at(double col, double row) const {
    double sum = 0;
    for (int i = 0; i < 4; ++i) sum += std::sin(kx[i] * col + ky[i] * row + phase[i]);
    return sum / 4.0;
  }
};

double lonOf(double col) {
  return kWest + col * kPixelLon;
}
double latOf(double row) {
  return kNorth - row * kPixelLat;
}

std::string point(double col, double row) {
  char text[64];
  std::snprintf(text, sizeof text, "[%.6f, %.6f]", lonOf(col), latOf(row));
  return text;
}

std::string ring(double c0, double r0, double c1, double r1) {
  return "[[" + point(c0, r0) + ", " + point(c1, r0) + ", " + point(c1, r1) + ", " + point(c0, r1) +
         ", " + point(c0, r0) + "]]";
}

std::string feature(const std::string& name, const std::string& kind, const std::string& type,
                    const std::string& coordinates) {
  return "    {\"type\": \"Feature\", \"properties\": {\"name\": \"" + name + "\", \"kind\": \"" +
         kind + "\"}, \"geometry\": {\"type\": \"" + type + "\", \"coordinates\": " + coordinates +
         "}}";
}

void writeCollection(const std::string& path, const std::vector<std::string>& features) {
  std::ofstream out(path, std::ios::binary);
  out << "{\n  \"type\": \"FeatureCollection\",\n  \"features\": [\n";
  for (std::size_t i = 0; i < features.size(); ++i) {
    out << features[i] << (i + 1 < features.size() ? ",\n" : "\n");
  }
  out << "  ]\n}\n";
}

}  // namespace

// The benchmark input: N x N pixels of 0.0002 x 0.00018 deg (about 16 x 20 m) from 123.6 E,
// 45.8 N, so the area stays inside UTM zone 51 up to N = 12000. Fields of 500 pixels with a
// seeded level each, plus pixel noise; uncompressed and tiled like a typical COG-less product.
int writeBenchRaster(const std::string& path, int n) {
  std::mt19937 rng(20250704u);
  std::vector<double> field_base(64 * 64);
  for (double& b : field_base) b = 50000 + uniform(rng) * 450000;
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  const char* options[] = {"TILED=YES", "BIGTIFF=IF_SAFER", nullptr};
  GDALDataset* ds = gtiff->Create(path.c_str(), n, n, 1, GDT_Float32, const_cast<char**>(options));
  if (!ds) return 2;
  double transform[6] = {123.6, 0.0002, 0, 45.8, 0, -0.00018};
  ds->SetGeoTransform(transform);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  std::vector<float> row(n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const double base = field_base[((r / 500) % 64) * 64 + (c / 500) % 64];
      row[c] = static_cast<float>(base + 30000 * (uniform(rng) - 0.5));
    }
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, r, n, 1, row.data(), n, 1, GDT_Float32, 0,
                                       0) != CE_None) {
      return 2;
    }
  }
  GDALClose(ds);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--bench-raster") {
    return writeBenchRaster(argv[2], std::stoi(argv[3]));
  }
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: hcpp_make_sample_data OUT_DIR [SEED] | --bench-raster FILE N\n");
    return 1;
  }
  const std::string dir = argv[1];
  const unsigned seed = argc == 3 ? static_cast<unsigned>(std::stoul(argv[2])) : 20250704u;
  std::mt19937 rng(seed);

  // Five fields on the paper's CCC scale (section 2.1: 100000-230000 III, 230000-410000 II,
  // above 410000 I), with roads between them.
  const std::vector<Field> fields = {
      {6, 8, 70, 52, 330000},     {76, 8, 154, 52, 250000},    {6, 60, 50, 112, 440000},
      {56, 60, 110, 112, 300000}, {116, 60, 154, 112, 180000},
  };
  std::vector<Waves> waves;
  for (std::size_t i = 0; i < fields.size(); ++i) waves.emplace_back(rng);
  // A stressed patch (pest or waterlogging) in two fields: the reason to spray.
  const double stress[2][3] = {{30, 28, 9}, {84, 88, 8}};  // col, row, radius

  std::vector<float> ccc(static_cast<std::size_t>(kCols) * kRows);
  for (int row = 0; row < kRows; ++row) {
    for (int col = 0; col < kCols; ++col) {
      // Pixel noise: the sum of three uniforms, roughly normal, +-1.5.
      const double noise = uniform(rng) + uniform(rng) + uniform(rng) - 1.5;
      double value = 45000 + 15000 * noise;  // grass, verges, bare ground: below the floor
      for (std::size_t f = 0; f < fields.size(); ++f) {
        const Field& fd = fields[f];
        if (col >= fd.col0 && col < fd.col1 && row >= fd.row0 && row < fd.row1) {
          value = fd.base * (1.0 + 0.6 * waves[f].at(col, row)) + 22000 * noise;
        }
      }
      for (const auto& s : stress) {
        const double d = std::hypot(col - s[0], row - s[1]);
        if (d < s[2]) value *= 0.45 + 0.55 * d / s[2];
      }
      // A drainage ditch running diagonally through the fields: water, very low CCC.
      if (std::abs((row - 10) - 0.55 * (col - 20)) < 0.8 && col > 20 && col < 150) value = 8000;
      // Outside the satellite swath (the north-east corner): no data.
      if (col - row > 130) {
        ccc[static_cast<std::size_t>(row) * kCols + col] = kNoData;
        continue;
      }
      ccc[static_cast<std::size_t>(row) * kCols + col] = static_cast<float>(std::max(0.0, value));
    }
  }

  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  const std::string tif = dir + "/changchun_ccc.tif";
  const char* options[] = {"COMPRESS=DEFLATE", "PREDICTOR=3", nullptr};
  GDALDataset* ds =
      gtiff->Create(tif.c_str(), kCols, kRows, 1, GDT_Float32, const_cast<char**>(options));
  if (!ds) {
    std::fprintf(stderr, "hcpp_make_sample_data: cannot create %s\n", tif.c_str());
    return 2;
  }
  double transform[6] = {kWest, kPixelLon, 0, kNorth, 0, -kPixelLat};
  ds->SetGeoTransform(transform);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(kNoData);
  band->SetDescription("CCC (synthetic, hcpp_make_sample_data)");
  ds->SetMetadataItem("HCPP_GENERATOR",
                      ("hcpp_make_sample_data seed " + std::to_string(seed)).c_str());
  if (band->RasterIO(GF_Write, 0, 0, kCols, kRows, ccc.data(), kCols, kRows, GDT_Float32, 0, 0) !=
      CE_None) {
    return 2;
  }
  GDALClose(ds);

  // The farm to spray: fields 1, 3 and 4 (west and centre), with the road between them.
  writeCollection(dir + "/field_boundary.geojson",
                  {feature("farm 1", "field boundary", "Polygon", ring(8, 10, 68, 50)),
                   feature("farm 2", "field boundary", "Polygon", ring(8, 62, 108, 110))});
  writeCollection(dir + "/obstacles.geojson",
                  {feature("farm building", "building", "Polygon", ring(40, 40, 45, 44)),
                   feature("grain store", "building", "Polygon", ring(70, 96, 74, 101)),
                   feature("shelter belt", "tree line", "LineString",
                           "[" + point(52, 64) + ", " + point(52, 108) + "]"),
                   feature("pole 1", "power pole", "Point", point(20, 80)),
                   feature("pole 2", "power pole", "Point", point(30, 80)),
                   feature("pole 3", "power pole", "Point", point(40, 80))});
  writeCollection(dir + "/stations.geojson",
                  {feature("station A", "charging station", "Point", point(8.5, 56)),
                   feature("station B", "charging station", "Point", point(108.5, 56))});
  std::printf("hcpp_make_sample_data: wrote %s and 3 GeoJSON files (seed %u)\n", tif.c_str(), seed);
  return 0;
}
