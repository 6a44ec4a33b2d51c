// GeoJSON, KML and GeoPackage exports. GeoJSON and GeoPackage are written with GDAL/OGR's own
// drivers; KML features are built the same way in a Memory dataset and written out by
// export_kml.cpp (GDAL's KML drivers are too slow or cannot write styles, see there).
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_feature.h>
#include <ogr_geometry.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>

#include "geo/export.h"
#include "geo/export_crs.h"
#include "geo/export_legs.h"
#include "geo/export_writers.h"
#include "geo/station_pads.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/gdal_support.h"

namespace hcpp::geo::detail {

namespace {

namespace fs = std::filesystem;

const char* kRoman[] = {"", "I", "II", "III", "IV", "V"};

struct FieldSpec {
  const char* name;
  OGRFieldType type;
  OGRFieldSubType subtype = OFSTNone;
};

const FieldSpec kLegFields[] = {
    {"name", OFTString},
    {"role", OFTString},
    {"leg", OFTInteger},
    {"segment", OFTInteger},
    {"kind", OFTString},
    {"style", OFTString},
    {"spray", OFTInteger, OFSTBoolean},
    {"level", OFTInteger},
    {"steps", OFTInteger},
    {"covered", OFTInteger},
    {"repeats", OFTInteger},
    {"recharges", OFTInteger},
    {"length_m", OFTReal},
    {"energy", OFTReal},
    {"start_s", OFTReal},
    {"end_s", OFTReal},
};
const FieldSpec kPointFields[] = {
    {"name", OFTString}, {"role", OFTString}, {"row", OFTInteger}, {"col", OFTInteger}};
const FieldSpec kFootprintFields[] = {
    {"name", OFTString},   {"role", OFTString},     {"row", OFTInteger}, {"col", OFTInteger},
    {"level", OFTInteger}, {"segment", OFTInteger}, {"leg", OFTInteger}};

// Where map coordinates go: WGS84 through PROJ for GeoJSON and KML, the map's own CRS for
// GeoPackage.
class Placer {
 public:
  Placer(const grid::TaskMap& map, bool to_wgs84) : geo_(map.geo()) {
    if (to_wgs84) wgs84_.emplace(map, "export");
  }
  OGRPoint point(grid::PointXY p) const {
    if (!wgs84_) return {p.x, p.y};
    const LonLat ll = wgs84_->toWgs84(p);
    return {ll.lon, ll.lat};
  }
  OGRPoint gridPoint(GridPoint p) const { return point(mapPoint(geo_, p)); }
  OGRPoint corner(int row, int col) const {
    return point({geo_.origin_x + col * geo_.cell_size, geo_.origin_y - row * geo_.cell_size});
  }

 private:
  grid::GeoRef geo_;
  std::optional<Wgs84Transform> wgs84_;
};

class LayerWriter {
 public:
  LayerWriter(GDALDataset* ds, const std::string& output, const char* name,
              OGRSpatialReference* srs, OGRwkbGeometryType type,
              const std::vector<FieldSpec>& fields, char** options)
      : output_(output) {
    layer_ = ds->CreateLayer(name, srs, type, options);
    if (!layer_) fail("could not create layer '" + std::string(name) + "'");
    for (const FieldSpec& spec : fields) {
      OGRFieldDefn field(spec.name, spec.type);
      field.SetSubType(spec.subtype);
      if (layer_->CreateField(&field) != OGRERR_NONE) fail("could not create a field");
    }
  }

  // Sets a field when this layer has it (the single GeoJSON layer has them all).
  template <typename T>
  void set(OGRFeature& feature, const char* name, T value) {
    const int index = feature.GetFieldIndex(name);
    if (index >= 0) feature.SetField(index, value);
  }

  OGRFeature make() { return OGRFeature(layer_->GetLayerDefn()); }

  void add(OGRFeature& feature, OGRGeometry* geometry, const std::string& style) {
    feature.SetGeometry(geometry);
    if (!style.empty()) feature.SetStyleString(("@" + style).c_str());
    if (layer_->CreateFeature(&feature) != OGRERR_NONE) fail("could not write a feature");
    ++count_;
  }
  int count() const { return count_; }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw InputError(output_ + ": GDAL " + what + " (" + grid::lastGdalMessage() + ")");
  }
  std::string output_;
  OGRLayer* layer_ = nullptr;
  int count_ = 0;
};

std::vector<FieldSpec> unionOf(std::initializer_list<std::vector<FieldSpec>> lists) {
  std::vector<FieldSpec> all;
  for (const auto& list : lists) {
    for (const FieldSpec& spec : list) {
      bool present = false;
      for (const FieldSpec& have : all) present = present || std::string(have.name) == spec.name;
      if (!present) all.push_back(spec);
    }
  }
  return all;
}

std::string legStyle(const RouteLeg& leg) {
  return std::string(legColourClass(leg.kind, leg.segment)) + (leg.spray ? "_spray" : "_transit");
}

std::string legName(const RouteLeg& leg, int index) {
  std::string name = "leg " + std::to_string(index) + ": " + legKindName(leg.kind);
  if (leg.spray) name += std::string(", spraying level ") + kRoman[leg.level];
  return name;
}

// QGIS loads a GeoPackage layer's default style from the `layer_styles` table (its own
// convention), not from a .qml beside the file, so the same styles go in there too, one row per
// layer.
void addGpkgDefaultStyles(GDALDataset* ds, const std::string& output, bool footprints) {
  CPLStringList table_options;
  table_options.SetNameValue("FID", "id");
  table_options.SetNameValue("DESCRIPTION", "QGIS layer styles");
  const std::vector<FieldSpec> fields = {{"f_table_catalog", OFTString},
                                         {"f_table_schema", OFTString},
                                         {"f_table_name", OFTString},
                                         {"f_geometry_column", OFTString},
                                         {"styleName", OFTString},
                                         {"styleQML", OFTString},
                                         {"styleSLD", OFTString},
                                         {"useAsDefault", OFTInteger, OFSTBoolean},
                                         {"description", OFTString},
                                         {"owner", OFTString},
                                         {"ui", OFTString},
                                         {"update_time", OFTDateTime}};
  LayerWriter styles(ds, output, "layer_styles", nullptr, wkbNone, fields, table_options.List());
  struct Row {
    const char* layer;
    const char* name;
    std::string qml;
  };
  std::vector<Row> rows = {{"route", "hcpp route", qgisRouteStyle()},
                           {"points", "hcpp points", qgisPointStyle()}};
  if (footprints) rows.push_back({"footprints", "hcpp footprints", qgisFootprintStyle()});
  for (const Row& row : rows) {
    OGRFeature feature = styles.make();
    styles.set(feature, "f_table_catalog", "");
    styles.set(feature, "f_table_schema", "");
    styles.set(feature, "f_table_name", row.layer);
    styles.set(feature, "f_geometry_column", "geom");
    styles.set(feature, "styleName", row.name);
    styles.set(feature, "styleQML", row.qml.c_str());
    styles.set(feature, "styleSLD", "");
    styles.set(feature, "useAsDefault", 1);
    styles.set(feature, "description", "hcpp: the paper's route colours");
    styles.set(feature, "owner", "");
    styles.set(feature, "ui", "");
    // A fixed time keeps the file deterministic.
    feature.SetField(feature.GetFieldIndex("update_time"), 2000, 1, 1, 0, 0, 0.0f, 100);
    styles.add(feature, nullptr, "");
  }
}

struct Target {
  const char* driver;
  const char* extension;
  bool wgs84;
  bool single_layer;  // GeoJSON holds one FeatureCollection per file
  bool kml = false;   // built in memory, then written by writeKmlDocument
};

Target targetFor(ExportFormat format) {
  switch (format) {
    case ExportFormat::Kml:
      return {"Memory", ".kml", true, false, true};
    case ExportFormat::Gpkg:
      return {"GPKG", ".gpkg", false, false};
    default:
      return {"GeoJSON", ".geojson", true, true};
  }
}

void removeQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

// The driver writes to `<temp><extension>` (so it picks the right flavour); once the dataset is
// closed without error it becomes the temp file writeAtomically renames into place. On any error
// the file and SQLite's sidecars (GeoPackage) are removed.
void writeDataset(const std::string& output, const std::string& temp, const Target& target,
                  const std::function<void(GDALDataset*)>& fill) {
  const std::string named = temp + target.extension;
  const auto cleanup = [&]() {
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) removeQuietly(named + suffix);
  };
  try {
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(target.driver);
    if (!driver && target.kml) driver = GetGDALDriverManager()->GetDriverByName("MEM");
    if (!driver) {
      throw InputError(output + ": this GDAL has no " + target.driver +
                       " driver; install GDAL with it or choose another --format");
    }
    // GeoPackage stamps tables with the current time; a fixed date keeps exports deterministic.
    CPLConfigOptionSetter fixed_date("OGR_CURRENT_DATE", "2000-01-01T00:00:00.000Z", true);
    GDALDataset* ds =
        driver->Create(target.kml ? "" : named.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    if (!ds) throw InputError(output + ": GDAL could not create the file (" + grid::lastGdalMessage() + ")");
    try {
      fill(ds);
      if (target.kml) writeKmlDocument(*ds, named, output);
    } catch (...) {
      GDALClose(ds);
      throw;
    }
    CPLErrorReset();
    GDALClose(ds);
    if (CPLGetLastErrorType() == CE_Failure || CPLGetLastErrorType() == CE_Fatal) {
      throw InputError(output + ": GDAL could not finish the file (" + grid::lastGdalMessage() + ")");
    }
    fs::rename(named, temp);
  } catch (...) {
    cleanup();
    throw;
  }
}

}  // namespace

ExportResult writeVectorExport(const grid::TaskMap& map, const grid::Route& route,
                               const std::string& output, const ExportOptions& options) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  grid::QuietGdalErrors quiet;

  const Target target = targetFor(options.format);
  const Placer placer(map, target.wgs84);
  const std::vector<RouteLeg> legs =
      exportLegs(map, route, options.settings.speed_m_s, options.simplify, options.clip_to_boundary,
                 options.step_seconds);

  OGRSpatialReference srs;
  OGRSpatialReference* layer_srs = nullptr;
  if (target.wgs84) {
    srs.SetWellKnownGeogCS("WGS84");
    layer_srs = &srs;
  } else if (map.geo().hasCrs()) {
    if (srs.importFromWkt(map.geo().crs_wkt.c_str()) != OGRERR_NONE) {
      throw InputError(output + ": the task map's CRS is not understood by GDAL");
    }
    layer_srs = &srs;
  }
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);

  ExportResult result;
  const auto fill = [&](GDALDataset* ds) {
    const std::vector<FieldSpec> leg_fields(std::begin(kLegFields), std::end(kLegFields));
    const std::vector<FieldSpec> point_fields(std::begin(kPointFields), std::end(kPointFields));
    const std::vector<FieldSpec> footprint_fields(std::begin(kFootprintFields),
                                                  std::end(kFootprintFields));
    // RFC 7946: WGS84 lon/lat without a crs member; 8 decimals (about 1 mm) so a cell centre
    // comes back within 1 cm.
    CPLStringList geojson_options;
    geojson_options.SetNameValue("RFC7946", "YES");
    geojson_options.SetNameValue("COORDINATE_PRECISION", "8");
    char** layer_options =
        options.format == ExportFormat::GeoJson ? geojson_options.List() : nullptr;

    std::unique_ptr<LayerWriter> route_layer, point_layer, footprint_layer;
    if (target.single_layer) {
      route_layer = std::make_unique<LayerWriter>(
          ds, output, "route", layer_srs, wkbUnknown,
          unionOf({leg_fields, point_fields, footprint_fields}), layer_options);
    } else {
      route_layer = std::make_unique<LayerWriter>(ds, output, "route", layer_srs, wkbLineString,
                                                  leg_fields, layer_options);
      point_layer = std::make_unique<LayerWriter>(ds, output, "points", layer_srs, wkbPoint,
                                                  point_fields, layer_options);
      if (options.footprints) {
        footprint_layer = std::make_unique<LayerWriter>(
            ds, output, "footprints", layer_srs, wkbPolygon, footprint_fields, layer_options);
      }
    }
    LayerWriter& points = point_layer ? *point_layer : *route_layer;
    LayerWriter& footprints = footprint_layer ? *footprint_layer : *route_layer;

    for (std::size_t i = 0; i < legs.size(); ++i) {
      const RouteLeg& leg = legs[i];
      OGRFeature feature = route_layer->make();
      route_layer->set(feature, "name", legName(leg, static_cast<int>(i)).c_str());
      route_layer->set(feature, "role", "path");
      route_layer->set(feature, "leg", static_cast<int>(i));
      route_layer->set(feature, "segment", leg.segment);
      route_layer->set(feature, "kind", legKindName(leg.kind));
      route_layer->set(feature, "style", legStyle(leg).c_str());
      route_layer->set(feature, "spray", leg.spray ? 1 : 0);
      route_layer->set(feature, "level", leg.level);
      route_layer->set(feature, "steps", leg.step_count);
      route_layer->set(feature, "covered", leg.covered);
      route_layer->set(feature, "repeats", leg.repeats);
      route_layer->set(feature, "recharges", leg.recharges);
      route_layer->set(feature, "length_m", leg.length_m);
      route_layer->set(feature, "energy", leg.energy);
      route_layer->set(feature, "start_s", leg.start_s);
      route_layer->set(feature, "end_s", leg.end_s);
      // A sortie's lines run from and to the station or start point the user gave, as the
      // missions fly (the legs themselves end at the cell's centre, where the route does).
      OGRLineString line;
      const auto add_pad = [&](GridPoint v) {
        if (v.row != std::floor(v.row) || v.col != std::floor(v.col)) return;  // not a centre
        const grid::Cell c{static_cast<int>(v.row), static_cast<int>(v.col)};
        if (const std::optional<grid::PointXY> pad = padOffCentre(map, c)) {
          const OGRPoint p = placer.point(*pad);
          line.addPoint(p.getX(), p.getY());
        }
      };
      const bool takes_off = i == 0 || legs[i - 1].recharges > 0;
      const bool lands = leg.recharges > 0 || i + 1 == legs.size();
      if (takes_off && !leg.vertices.empty()) add_pad(leg.vertices.front());
      for (GridPoint v : leg.vertices) {
        const OGRPoint p = placer.gridPoint(v);
        line.addPoint(p.getX(), p.getY());
      }
      if (lands && !leg.vertices.empty()) add_pad(leg.vertices.back());
      route_layer->add(feature, &line, legStyle(leg));
    }

    const auto add_point = [&](grid::Cell c, const char* role, const std::string& name) {
      OGRFeature feature = points.make();
      points.set(feature, "name", name.c_str());
      points.set(feature, "role", role);
      points.set(feature, "row", c.row);
      points.set(feature, "col", c.col);
      // A station or start the user placed is drawn where they put it, as the missions fly.
      OGRPoint p = placer.point(padOrCentre(map, c));
      points.add(feature, &p, role);
    };
    for (std::size_t i = 0; i < map.stations().size(); ++i) {
      add_point(map.stations()[i], "station", "charging station " + std::to_string(i + 1));
    }
    add_point(route.start, "start", "start");
    add_point(route.steps.empty() ? route.start : route.steps.back().cell, "end", "end");

    if (options.footprints) {
      for (std::size_t i = 0; i < legs.size(); ++i) {
        for (int s = legs[i].first_step; s < legs[i].first_step + legs[i].step_count; ++s) {
          const grid::RouteStep& step = route.steps[s];
          if (step.event != grid::StepEvent::Cover) continue;
          OGRFeature feature = footprints.make();
          footprints.set(feature, "name",
                         ("sprayed cell " + std::to_string(step.cell.row) + "," +
                          std::to_string(step.cell.col))
                             .c_str());
          footprints.set(feature, "role", "footprint");
          footprints.set(feature, "row", step.cell.row);
          footprints.set(feature, "col", step.cell.col);
          footprints.set(feature, "level", step.level);
          footprints.set(feature, "segment", step.segment);
          footprints.set(feature, "leg", static_cast<int>(i));
          OGRLinearRing ring;
          const int r = step.cell.row;
          const int c = step.cell.col;
          // Counter-clockwise exterior ring, as RFC 7946 asks.
          for (const auto& [cr, cc] :
               {std::pair{r, c}, {r + 1, c}, {r + 1, c + 1}, {r, c + 1}, {r, c}}) {
            const OGRPoint p = placer.corner(cr, cc);
            ring.addPoint(p.getX(), p.getY());
          }
          OGRPolygon polygon;
          polygon.addRing(&ring);
          footprints.add(feature, &polygon, "footprint");
        }
      }
    }
    if (options.format == ExportFormat::Gpkg) addGpkgDefaultStyles(ds, output, options.footprints);
    result.features = route_layer->count() + (point_layer ? point_layer->count() : 0) +
                      (footprint_layer ? footprint_layer->count() : 0);
  };

  // One style per geometry type: QGIS refuses a line style on the point layer.
  std::vector<std::pair<std::string, std::string>> styles = {
      {qgisStylePath(output), qgisRouteStyle()}, {qgisPointStylePath(output), qgisPointStyle()}};
  if (options.footprints) styles.emplace_back(qgisFootprintStylePath(output), qgisFootprintStyle());
  for (const auto& style : styles) {
    if (style.first == output) {
      throw InputError(output + ": a vector export cannot be named like its QGIS style " +
                       "(.qml); choose another file name");
    }
  }
  grid::writeAtomically(output, [&](const std::string& temp) {
    writeDataset(output, temp, target, fill);
    // The styles go into place before the dataset's rename; if one fails, the ones already
    // written go too, so a failed export leaves none of its files.
    std::vector<std::string> written;
    try {
      for (const auto& [path, text] : styles) {
        grid::writeTextAtomically(path, text);
        written.push_back(path);
      }
    } catch (...) {
      for (const std::string& path : written) removeQuietly(path);
      throw;
    }
  });
  result.files = {output};
  for (const auto& style : styles) result.files.push_back(style.first);
  return result;
}

}  // namespace hcpp::geo::detail
