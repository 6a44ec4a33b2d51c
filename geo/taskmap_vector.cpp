// Task map: field boundaries, obstacles and stations from OGR vector files.
#include "geo/taskmap_parts.h"

#include <gdal_alg.h>
#include <ogrsf_frmts.h>

#include <cctype>

#include "grid/errors.h"

namespace hcpp::geo::taskmap_detail {

using detail::lastGdalMessage;
using detail::makeTransform;
using detail::QuietGdalErrors;
using detail::TransformPtr;

namespace {

// A zipped vector file (a shapefile's parts, a GeoJSON) opens through GDAL's /vsizip/.
std::string vectorPath(const std::string& path) {
  const std::string::size_type dot = path.rfind('.');
  const bool zip = dot != std::string::npos && path.size() - dot == 4 &&
                   std::tolower(static_cast<unsigned char>(path[dot + 1])) == 'z' &&
                   std::tolower(static_cast<unsigned char>(path[dot + 2])) == 'i' &&
                   std::tolower(static_cast<unsigned char>(path[dot + 3])) == 'p';
  return zip && path.rfind("/vsi", 0) != 0 ? "/vsizip/" + path : path;
}

}  // namespace

// Every feature geometry of every layer, transformed into `to`. A layer without a CRS is taken
// as WGS84 longitude/latitude, which is what GeoJSON means.
Geometries readGeometries(const std::string& path, const std::string& what,
                          const OGRSpatialReference& to, bool one_dataset) {
  if (!fileExists(path)) throw InputError(what + ": file not found; check the path");
  QuietGdalErrors quiet;
  DatasetPtr ds(GDALDataset::Open(vectorPath(path).c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  if (!ds) {
    throw InputError(what +
                     ": not a vector file OGR can read; give GeoJSON, shapefile, "
                     "GeoPackage, KML or a .zip of one");
  }
  if (one_dataset) {
    const std::string driver = ds->GetDriver() ? ds->GetDriver()->GetDescription() : "";
    std::string names;
    int with_features = 0;
    for (OGRLayer* layer : ds->GetLayers()) {
      if (layer->GetFeatureCount() == 0) continue;
      ++with_features;
      names += (names.empty() ? "" : ", ") + std::string(layer->GetName());
    }
    if (with_features > 1 && (driver == "GPKG" || driver == "SQLite" || driver == "OpenFileGDB" ||
                              driver == "FileGDB")) {
      throw InputError(what + ": holds " + std::to_string(with_features) + " layers (" + names +
                       "); export the one you mean, e.g. ogr2ogr -f GeoJSON layer.geojson " + path +
                       " LAYER");
    }
  }
  Geometries out;
  const OGRSpatialReference wgs84 = detail::wgs84LonLat();
  for (OGRLayer* layer : ds->GetLayers()) {
    const OGRSpatialReference* layer_srs = layer->GetSpatialRef();
    TransformPtr transform = makeTransform(layer_srs ? *layer_srs : wgs84, to);
    if (!transform) {
      throw InputError(what + ": its CRS cannot be transformed to the task-map CRS; reproject it");
    }
    layer->ResetReading();
    for (auto& feature : *layer) {
      const OGRGeometry* geometry = feature->GetGeometryRef();
      if (!geometry || geometry->IsEmpty()) continue;
      const bool lon_lat = !layer_srs || layer_srs->IsGeographic();
      out.push_back(lon_lat ? transformedLonLat(*geometry, transform.get(), what)
                            : transformed(*geometry, transform.get(), what));
    }
  }
  return out;
}

// The union of the polygons (linearised), or nullptr when there are none.
std::unique_ptr<OGRGeometry> polygonUnion(const Geometries& geometries) {
  auto collection = std::make_unique<OGRMultiPolygon>();
  for (const auto& g : geometries) {
    std::unique_ptr<OGRGeometry> linear(g->getLinearGeometry());
    if (!linear) continue;
    const OGRwkbGeometryType type = wkbFlatten(linear->getGeometryType());
    if (type == wkbPolygon) {
      collection->addGeometry(linear.get());
    } else if (type == wkbMultiPolygon || type == wkbGeometryCollection) {
      for (const OGRGeometry* part : *linear->toGeometryCollection()) {
        if (wkbFlatten(part->getGeometryType()) == wkbPolygon) collection->addGeometry(part);
      }
    }
  }
  if (collection->IsEmpty()) return nullptr;
  std::unique_ptr<OGRGeometry> merged(collection->UnionCascaded());
  if (!merged) return std::unique_ptr<OGRGeometry>(collection.release());
  return merged;
}

std::vector<std::uint8_t> rasterize(const std::vector<OGRGeometry*>& geometries,
                                    const TargetGrid& grid, bool all_touched,
                                    const std::string& what) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(grid.rows) * grid.cols, 0);
  if (geometries.empty()) return mask;
  double transform[6];
  grid.geoTransform(transform);
  DatasetPtr ds = memDataset(grid.cols, grid.rows, transform, grid.wkt, {{mask.data(), GDT_Byte}});
  int band = 1;
  std::vector<double> burn(geometries.size(), 1.0);
  std::vector<OGRGeometryH> handles;
  for (OGRGeometry* g : geometries) handles.push_back(OGRGeometry::ToHandle(g));
  const char* options[] = {all_touched ? "ALL_TOUCHED=TRUE" : "ALL_TOUCHED=FALSE", nullptr};
  QuietGdalErrors quiet;
  if (GDALRasterizeGeometries(GDALDataset::ToHandle(ds.get()), 1, &band,
                              static_cast<int>(handles.size()), handles.data(), nullptr, nullptr,
                              burn.data(), const_cast<char**>(options), nullptr,
                              nullptr) != CE_None) {
    throw InputError(what + ": cannot be rasterised: " + lastGdalMessage());
  }
  return mask;
}

}  // namespace hcpp::geo::taskmap_detail
