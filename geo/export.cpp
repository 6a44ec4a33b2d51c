#include "geo/export.h"

#include <filesystem>

#include "geo/export_legs.h"
#include "geo/export_writers.h"

namespace hcpp::geo {

std::string qgisStylePath(const std::string& output) {
  return std::filesystem::path(output).replace_extension(".qml").string();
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
