#pragma once
// Internal to hcpp_geo: the writers behind geo::exportRoute, one per family of formats.
#include <string>

#include "geo/export.h"

class GDALDataset;

namespace hcpp::geo::detail {

// GeoJSON, KML or GeoPackage through the GDAL/OGR drivers, plus the .qml styles beside it.
ExportResult writeVectorExport(const grid::TaskMap& map, const grid::Route& route,
                               const std::string& output, const ExportOptions& options);

// Writes the layers of `source` (an OGR dataset in WGS84, one KML Document per layer) to `path`
// as KML with the route styles; errors name `output`.
void writeKmlDocument(GDALDataset& source, const std::string& path, const std::string& output);

// QGroundControl .plan or QGC WPL 110 .waypoints.
ExportResult writeMissionExport(const grid::TaskMap& map, const grid::Route& route,
                                const std::string& output, const ExportOptions& options);

// The QGIS style for the route line layer: a categorized renderer on the `style` field.
std::string qgisRouteStyle();
// For the point layer (stations, start, end): a categorized renderer on the `role` field.
std::string qgisPointStyle();
// For the footprint polygons.
std::string qgisFootprintStyle();

}  // namespace hcpp::geo::detail
