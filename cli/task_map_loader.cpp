#include "cli/task_map_loader.h"

#include <filesystem>

#include "grid/errors.h"
#include "grid/map_format.h"
#include "grid/taskmap_geotiff.h"

namespace hcpp::cli {

std::string taskMapFormatName(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".map") return "map";
  if (ext == ".tif" || ext == ".tiff") return "geotiff";
  return "";
}

grid::TaskMap loadTaskMap(const std::string& path) {
  const std::string format = taskMapFormatName(path);
  if (format == "map") return grid::readMapFile(path);
  if (format == "geotiff") return grid::readTaskMapGeoTiff(path);
  throw InputError(path + ": not a task map this build reads; give a .map file or a task-map "
                          "GeoTIFF (.tif)");
}

}  // namespace hcpp::cli
