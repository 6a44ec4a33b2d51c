#include "geo/export.h"

#include <algorithm>

#include <cstdio>
#include <filesystem>

#include "geo/export_legs.h"
#include "geo/export_writers.h"
#include "grid/errors.h"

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

std::string sortieMissionPath(const std::string& output, int index, int count) {
  const int width = std::max(2, static_cast<int>(std::to_string(std::max(count, index)).size()));
  char number[32];
  std::snprintf(number, sizeof number, ".sortie-%0*d", width, index);
  const std::filesystem::path path(output);
  return std::filesystem::path(path).replace_extension(number + path.extension().string()).string();
}

std::vector<std::string> existingSortieMissionFiles(const std::string& output) {
  const std::filesystem::path path(output);
  const std::string prefix = path.stem().string() + ".sortie-";
  const std::string extension = path.extension().string();
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + extension.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - extension.size(), extension.size(), extension) != 0) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - extension.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    found.push_back((path.parent_path() / name).string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

ExportResult exportRoute(const grid::TaskMap& map, const grid::Route& route,
                         const std::string& output, const ExportOptions& options) {
  checkRouteFitsMap(map, route, "route for " + output);
  validateExportSettings(options.settings, "export");
  if (options.format == ExportFormat::Waypoints && options.settings.spray_command == "actuator") {
    // A .waypoints line has no "no change" value, so the other actuator sets would be reset.
    throw InputError(output +
                     ": a .waypoints file cannot carry MAV_CMD_DO_SET_ACTUATOR's "
                     "unchanged sets; export a .plan for PX4");
  }
  switch (options.format) {
    case ExportFormat::Plan:
    case ExportFormat::Waypoints:
      return detail::writeMissionExport(map, route, output, options);
    default:
      return detail::writeVectorExport(map, route, output, options);
  }
}

}  // namespace hcpp::geo
