#include "cli/task_map_loader.h"

#include <unistd.h>

#include <filesystem>

#include "grid/atomic_file.h"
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

grid::TaskMap loadTaskMap(const std::string& path, const std::string& or_else) {
  const std::string format = taskMapFormatName(path);
  if (format == "map") return grid::readMapFile(path);
  if (format == "geotiff") return grid::readTaskMapGeoTiff(path);
  // Both readers say when their file is missing; a name of no known kind is checked here.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError(path + ": file not found; check the path");
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  const bool model = ext == ".pt" || ext == ".ckpt";
  throw InputError(path +
                   (model ? ": a model file (hcpp train writes them), not a task map"
                          : ": not a task map this build reads") +
                   "; give a .map file" + (or_else.empty() ? " or " : ", ") +
                   "a task-map GeoTIFF (.tif)" + (or_else.empty() ? "" : " or " + or_else));
}

std::string findFileOfRoute(const std::string& route_path, const std::string& named_path) {
  namespace fs = std::filesystem;
  const fs::path named(named_path);
  std::error_code ec;
  if (named.is_absolute()) {
    if (fs::exists(named, ec)) return named.string();
  } else {
    const fs::path beside = fs::path(route_path).parent_path() / named;
    if (fs::exists(beside, ec)) return beside.string();
    if (fs::exists(named, ec)) return named.string();
  }
  // Routes written before map paths were kept relative to the route's folder name the map as
  // seen from where hcpp ran; a folder copied elsewhere still holds the map by its file name.
  const fs::path by_name = fs::path(route_path).parent_path() / named.filename();
  if (!named.filename().empty() && fs::exists(by_name, ec)) return by_name.string();
  return "";
}

std::string resolveRouteMapPath(const std::string& route_path, const grid::Route& route,
                                const std::string& override_path) {
  if (!override_path.empty()) return override_path;
  const std::string found = findFileOfRoute(route_path, route.map_path);
  if (!found.empty()) return found;
  throw InputError(route_path + ": its task map '" + route.map_path +
                   "' was not found (from the route's folder, the current folder, or by its file "
                   "name next to the route); give it with --map");
}

void refuseToOverwrite(const std::string& output, const std::vector<std::string>& inputs,
                       const std::string& option) {
  for (const std::string& in : inputs) {
    if (!in.empty() && grid::sameFile(output, in)) {
      throw InputError(option + " " + output + ": is also an input (" + in +
                       "); choose another output path");
    }
  }
}

void checkOutputPath(const std::string& path, const std::string& option) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path().empty()
                                           ? std::filesystem::path(".")
                                           : std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec) || ::access(folder.c_str(), W_OK) != 0) {
    const char* why = !std::filesystem::exists(folder, ec)        ? "' does not exist"
                      : !std::filesystem::is_directory(folder, ec) ? "' is a file, not a folder"
                                                                   : "' is not writable";
    throw InputError(option + " " + path + ": output folder '" + folder.string() + why +
                     "; choose another path");
  }
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError(option + " " + path +
                     ": is not a regular file (a device, folder or pipe); give a file path");
  }
}

}  // namespace hcpp::cli
