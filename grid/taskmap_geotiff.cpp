#include "grid/taskmap_geotiff.h"

#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <system_error>
#include <vector>

#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/gdal_support.h"

namespace hcpp::grid {

namespace {


// Free-form TaskMap::metadata() entries live in their own metadata domain so they can never
// collide with GDAL's own items (AREA_OR_POINT, ...) or with the structural HCPP_* keys.
constexpr const char* kMetadataDomain = "HCPP_METADATA";

std::string cellsText(const std::vector<Cell>& cells) {
  std::ostringstream out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    out << (i ? ";" : "") << cells[i].row << "," << cells[i].col;
  }
  return out.str();
}

std::vector<Cell> parseCells(const std::string& text, const std::string& path,
                             const std::string& key) {
  std::vector<Cell> cells;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ';')) {
    if (item.empty()) continue;
    Cell c;
    char comma = 0;
    std::istringstream in(item);
    if (!(in >> c.row >> comma >> c.col) || comma != ',' || !(in >> std::ws).eof()) {
      throw InputError(path + ": metadata " + key + " '" + text +
                       "' is not a list of row,col pairs; rewrite the file with hcpp taskmap");
    }
    cells.push_back(c);
  }
  return cells;
}

std::uint32_t blend(std::uint32_t from, std::uint32_t to, double t) {
  std::uint32_t out = 0;
  for (int shift : {16, 8, 0}) {
    const double a = (from >> shift) & 0xff;
    const double b = (to >> shift) & 0xff;
    out |= static_cast<std::uint32_t>(std::lround(a + (b - a) * t)) << shift;
  }
  return out;
}

bool isKnownCode(std::uint8_t code) {
  return code <= kMaxLevels || code == kTiffStation || code == kTiffStart ||
         code == kTiffStartStation || code == kTiffObstacle;
}

}  // namespace

bool isGeoTiffPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".tif" || ext == ".tiff";
}

std::uint32_t taskMapColour(std::uint8_t code, int levels) {
  if (code == kTiffNonTask) return 0xffffff;
  if (code == kTiffObstacle) return 0x08306b;
  if (code == kTiffStation) return 0xe31a1c;
  if (code == kTiffStart) return 0x33a02c;
  if (code == kTiffStartStation) return 0x1b7837;
  if (code >= 1 && code <= kMaxLevels) {
    // Level 1 is the darkest of the blues, level K the lightest.
    const double t = levels <= 1 ? 0.0 : (code - 1.0) / (std::max(levels, int(code)) - 1.0);
    return blend(0x2171b5, 0xc6dbef, t);
  }
  return 0x000000;
}

std::string taskMapClassName(std::uint8_t code) {
  static const char* kRoman[] = {"I", "II", "III", "IV", "V"};
  if (code == kTiffNonTask) return "non-task";
  if (code >= 1 && code <= kMaxLevels) return std::string("priority ") + kRoman[code - 1];
  if (code == kTiffStation) return "charging station";
  if (code == kTiffStart) return "start";
  if (code == kTiffStartStation) return "start on charging station";
  if (code == kTiffObstacle) return "obstacle";
  return "unknown";
}

void writeTaskMapGeoTiff(const std::string& path, const TaskMap& map) {
  if (!map.geo().hasCrs()) {
    throw InputError(path +
                     ": the task map has no CRS; a GeoTIFF needs a georeferenced map "
                     "(write a .map file instead)");
  }
  std::vector<std::uint8_t> codes = map.codes();
  for (Cell s : map.stations()) codes[map.index(s)] = kTiffStation;
  codes[map.index(map.start())] = map.isStation(map.start()) ? kTiffStartStation : kTiffStart;

  GDALAllRegister();
  writeAtomically(path, [&](const std::string& temp) {
    QuietGdalErrors quiet;
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) throw InputError(path + ": this GDAL has no GTiff driver; reinstall GDAL");
    const char* create_options[] = {"COMPRESS=DEFLATE", "PREDICTOR=1", nullptr};
    DatasetPtr ds(driver->Create(temp.c_str(), map.cols(), map.rows(), 1, GDT_Byte,
                                 const_cast<char**>(create_options)));
    if (!ds) throw InputError(path + ": cannot create the GeoTIFF: " + lastGdalMessage());
    double transform[6];
    map.geo().toGeoTransform(transform);
    ds->SetGeoTransform(transform);
    ds->SetProjection(map.geo().crs_wkt.c_str());

    ds->SetMetadataItem("HCPP_SCHEMA", kTaskMapSchema);
    ds->SetMetadataItem("HCPP_SCHEMA_VERSION", std::to_string(kTaskMapSchemaVersion).c_str());
    ds->SetMetadataItem("HCPP_LEVELS", std::to_string(map.levels()).c_str());
    ds->SetMetadataItem("HCPP_STATIONS", cellsText(map.stations()).c_str());
    ds->SetMetadataItem("HCPP_START", cellsText({map.start()}).c_str());
    // The GeoTIFF keys hold the CRS, but GDAL may spell it back differently; keeping the exact
    // text makes the round trip give the same TaskMap.
    ds->SetMetadataItem("HCPP_CRS_WKT", map.geo().crs_wkt.c_str());
    if (!map.geo().crs_definition.empty()) {
      ds->SetMetadataItem("HCPP_CRS_DEFINITION", map.geo().crs_definition.c_str());
    }
    for (const auto& [key, value] : map.metadata()) {
      ds->SetMetadataItem(key.c_str(), value.c_str(), kMetadataDomain);
    }

    GDALRasterBand* band = ds->GetRasterBand(1);
    band->SetDescription("hcpp task-map class codes");
    GDALColorTable table;
    for (int code = 0; code < 256; ++code) {
      const auto byte = static_cast<std::uint8_t>(code);
      const std::uint32_t rgb = isKnownCode(byte) ? taskMapColour(byte, map.levels()) : 0;
      const GDALColorEntry entry{static_cast<short>(rgb >> 16),
                                 static_cast<short>((rgb >> 8) & 0xff),
                                 static_cast<short>(rgb & 0xff), 255};
      table.SetColorEntry(code, &entry);
    }
    band->SetColorTable(&table);
    for (int code = 0; code < 256; ++code) {
      const auto byte = static_cast<std::uint8_t>(code);
      if (!isKnownCode(byte) || (byte >= 1 && byte <= kMaxLevels && byte > map.levels())) continue;
      band->SetMetadataItem(("CLASS_" + std::to_string(code)).c_str(),
                            taskMapClassName(byte).c_str());
    }
    if (band->RasterIO(GF_Write, 0, 0, map.cols(), map.rows(), codes.data(), map.cols(), map.rows(),
                       GDT_Byte, 0, 0) != CE_None) {
      throw InputError(path + ": could not write the GeoTIFF: " + lastGdalMessage());
    }
    CPLErrorReset();
    ds.reset();  // closing flushes the file; a failure there shows as GDAL's last error
    if (CPLGetLastErrorType() >= CE_Failure) {
      throw InputError(path + ": could not write the GeoTIFF (disk full?): " + lastGdalMessage());
    }
  });
}

TaskMap readTaskMapGeoTiff(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path + ": file not found; check the path");
  GDALAllRegister();
  QuietGdalErrors quiet;
  const char* drivers[] = {"GTiff", nullptr};
  DatasetPtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, drivers));
  if (!ds) {
    throw InputError(path + ": not a readable GeoTIFF (" + lastGdalMessage() +
                     "); give a task map made by hcpp taskmap");
  }
  if (ds->GetRasterCount() != 1 || ds->GetRasterBand(1)->GetRasterDataType() != GDT_Byte) {
    throw InputError(path +
                     ": not a task-map GeoTIFF (expected one Byte band of class codes); "
                     "make one with hcpp taskmap");
  }
  double transform[6];
  if (ds->GetGeoTransform(transform) != CE_None || ds->GetSpatialRef() == nullptr) {
    throw InputError(path +
                     ": the task-map GeoTIFF has no georeference; make it with hcpp "
                     "taskmap");
  }
  if (transform[2] != 0.0 || transform[4] != 0.0 || transform[1] <= 0.0 ||
      transform[5] != -transform[1]) {
    throw InputError(path +
                     ": the task-map GeoTIFF must be a north-up grid of square cells; "
                     "make it with hcpp taskmap");
  }
  const int rows = ds->GetRasterYSize();
  const int cols = ds->GetRasterXSize();
  // A GeoTIFF's size is whatever its header says: a 300 KB sparse file can declare 50000 x 50000
  // cells, which were allocated before anything else was checked (found fuzzing the reader).
  // 10^8 cells (10 000 x 10 000: 110 km at 11 m) is far past what any planner handles, and keeps
  // rows * cols inside int for the cell loops here and in TaskMap.
  constexpr long long kMaxCells = 100'000'000;
  if (static_cast<long long>(rows) * cols > kMaxCells) {
    throw InputError(path + ": " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " cells is more than a task map may have (100000000); make it with a "
                     "larger cell size (hcpp taskmap --cell-size)");
  }
  std::vector<std::uint8_t> codes(static_cast<std::size_t>(rows) * cols);
  if (ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, cols, rows, codes.data(), cols, rows, GDT_Byte,
                                     0, 0) != CE_None) {
    throw InputError(path + ": cannot read the GeoTIFF: " + lastGdalMessage());
  }

  auto item = [&](const char* key) -> std::string {
    const char* value = ds->GetMetadataItem(key);
    return value ? value : "";
  };
  const std::string schema = item("HCPP_SCHEMA");
  if (!schema.empty() && (schema != kTaskMapSchema ||
                          item("HCPP_SCHEMA_VERSION") != std::to_string(kTaskMapSchemaVersion))) {
    throw InputError(path + ": task-map schema '" + schema + "' version " +
                     item("HCPP_SCHEMA_VERSION") +
                     " is not supported by this hcpp; remake it "
                     "with hcpp taskmap");
  }

  int highest_level = 0;
  std::vector<Cell> coded_stations;
  std::vector<Cell> coded_starts;
  for (int i = 0; i < rows * cols; ++i) {
    const std::uint8_t code = codes[i];
    const Cell cell{i / cols, i % cols};
    if (!isKnownCode(code)) {
      throw InputError(path + ": cell (row " + std::to_string(cell.row) + ", col " +
                       std::to_string(cell.col) + ") has code " + std::to_string(code) +
                       ", not a task-map class (0-5, 250-252, 255); see docs/formats.md");
    }
    if (code >= 1 && code <= kMaxLevels) highest_level = std::max(highest_level, int(code));
    if (code == kTiffStation || code == kTiffStartStation) coded_stations.push_back(cell);
    if (code == kTiffStart || code == kTiffStartStation) coded_starts.push_back(cell);
  }

  int levels = std::max(1, highest_level);
  if (!item("HCPP_LEVELS").empty()) {
    try {
      levels = std::stoi(item("HCPP_LEVELS"));
    } catch (const std::exception&) {
      levels = -1;
    }
    if (levels < std::max(1, highest_level) || levels > kMaxLevels) {
      throw InputError(path + ": metadata HCPP_LEVELS '" + item("HCPP_LEVELS") +
                       "' does not fit the cells; remake the file with hcpp taskmap");
    }
  }

  TaskMap map(rows, cols, levels);
  for (int i = 0; i < rows * cols; ++i) {
    const std::uint8_t code = codes[i];
    const Cell cell{i / cols, i % cols};
    if (code == kTiffObstacle) {
      map.set(cell, CellClass::obstacle());
    } else if (code >= 1 && code <= kMaxLevels) {
      map.set(cell, CellClass::priority(code));
    }
  }

  // The metadata keeps the stations' order (the first is the default start); a GeoTIFF edited
  // in a GIS may only have the codes, which are read in row order.
  const std::vector<Cell> stations = item("HCPP_STATIONS").empty() && schema.empty()
                                         ? coded_stations
                                         : parseCells(item("HCPP_STATIONS"), path, "HCPP_STATIONS");
  std::vector<Cell> starts = item("HCPP_START").empty()
                                 ? coded_starts
                                 : parseCells(item("HCPP_START"), path, "HCPP_START");
  try {
    for (Cell s : stations) map.addStation(s);
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what() + "; remake the file with hcpp taskmap");
  }
  if (starts.size() != 1) {
    throw InputError(path + ": the task map needs exactly one start (code 251 or 252), found " +
                     std::to_string(starts.size()) + "; remake it with hcpp taskmap --start");
  }
  try {
    map.setStart(starts.front());
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what() + "; remake the file with hcpp taskmap");
  }

  GeoRef& geo = map.geo();
  geo.origin_x = transform[0];
  geo.origin_y = transform[3];
  geo.cell_size = transform[1];
  const std::string stored_wkt = item("HCPP_CRS_WKT");
  OGRSpatialReference stored;
  if (!stored_wkt.empty() && stored.importFromWkt(stored_wkt.c_str()) == OGRERR_NONE &&
      stored.IsSame(ds->GetSpatialRef())) {
    geo.crs_wkt = stored_wkt;
    geo.crs_definition = item("HCPP_CRS_DEFINITION");
  } else {
    // Made or reprojected elsewhere: the GeoTIFF's own CRS is the truth.
    char* wkt = nullptr;
    const char* options[] = {"FORMAT=WKT2_2018", nullptr};
    ds->GetSpatialRef()->exportToWkt(&wkt, options);
    geo.crs_wkt = wkt ? wkt : "";
    CPLFree(wkt);
  }

  char** entries = ds->GetMetadata(kMetadataDomain);
  for (int i = 0; entries && entries[i]; ++i) {
    char* key = nullptr;
    const char* value = CPLParseNameValue(entries[i], &key);
    if (key) map.metadata()[key] = value ? value : "";
    CPLFree(key);
  }
  return map;
}

std::string qmlPathFor(const std::string& tiff_path) {
  return std::filesystem::path(tiff_path).replace_extension(".qml").string();
}

std::string taskMapQml(const TaskMap& map) {
  std::vector<std::uint8_t> codes = {kTiffNonTask};
  for (int k = 1; k <= map.levels(); ++k) codes.push_back(static_cast<std::uint8_t>(k));
  for (std::uint8_t c : {kTiffStation, kTiffStart, kTiffStartStation, kTiffObstacle}) {
    codes.push_back(c);
  }
  std::ostringstream out;
  out << "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
      << "<qgis version=\"3.22\" styleCategories=\"Symbology\">\n"
      << "  <pipe>\n"
      << "    <rasterrenderer type=\"paletted\" band=\"1\" opacity=\"1\" alphaBand=\"-1\">\n"
      << "      <colorPalette>\n";
  for (std::uint8_t code : codes) {
    char colour[8];
    std::snprintf(colour, sizeof colour, "#%06x", taskMapColour(code, map.levels()));
    // Non-task cells are see-through so the basemap shows the field's surroundings.
    const int alpha = code == kTiffNonTask ? 0 : 255;
    out << "        <paletteEntry value=\"" << int(code) << "\" color=\"" << colour
        << "\" alpha=\"" << alpha << "\" label=\"" << taskMapClassName(code) << "\"/>\n";
  }
  out << "      </colorPalette>\n"
      << "    </rasterrenderer>\n"
      << "  </pipe>\n"
      << "</qgis>\n";
  return out.str();
}

}  // namespace hcpp::grid
