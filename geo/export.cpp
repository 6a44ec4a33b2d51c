#include "geo/export.h"

#include <cstdio>
#include <filesystem>

#include "geo/export_legs.h"
#include "geo/export_writers.h"

namespace hcpp::geo {

std::string qgisStylePath(const std::string& output) {
  return std::filesystem::path(output).replace_extension(".qml").string();
}

std::string qgisPointStylePath(const std::string& output) {
  return std::filesystem::path(output).replace_extension(".points.qml").string();
}

std::string qgisFootprintStylePath(const std::string& output) {
  return std::filesystem::path(output).replace_extension(".footprints.qml").string();
}

std::string sortieMissionPath(const std::string& output, int index) {
  char number[16];
  std::snprintf(number, sizeof number, ".sortie-%02d", index);
  const std::filesystem::path path(output);
  return std::filesystem::path(path).replace_extension(number + path.extension().string()).string();
}

ExportResult exportRoute(const grid::TaskMap& map, const grid::Route& route,
                         const std::string& output, const ExportOptions& options) {
  checkRouteFitsMap(map, route, "route for " + output);
  validateExportSettings(options.settings, "export");
  switch (options.format) {
    case ExportFormat::Plan:
    case ExportFormat::Waypoints:
      return detail::writeMissionExport(map, route, output, options);
    default:
      return detail::writeVectorExport(map, route, output, options);
  }
}

}  // namespace hcpp::geo
