#pragma once
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"

namespace hcpp::cli {

// Every planner command accepts a task map in any format grid/ reads; this picks the reader.
// `or_else` names what else the command takes, for the hint of a file of no known kind ("a
// route (route.json)" for info).
grid::TaskMap loadTaskMap(const std::string& path, const std::string& or_else = "");

// "map" for the text format, "geotiff" for a task-map GeoTIFF.
std::string taskMapFormatName(const std::string& path);

// A file a route names (its map, its model), as found: a relative path is looked up next to the
// route file first (routes travel with their maps), then in the current folder, then by its file
// name next to the route. Empty when it is found nowhere.
std::string findFileOfRoute(const std::string& route_path, const std::string& named);

// The task map a route was planned on (findFileOfRoute). `override_path` (a --map option) wins
// when given. Throws InputError when it is not found.
std::string resolveRouteMapPath(const std::string& route_path, const grid::Route& route,
                                const std::string& override_path);

// The one "output is also an input" check, before any work is done: throws InputError naming
// `option` and `output` when writing it would overwrite one of `inputs` (empty ones are skipped).
void refuseToOverwrite(const std::string& output, const std::vector<std::string>& inputs,
                       const std::string& option = "-o");

// Outputs are checked before the work starts, so a failure cannot come at its end: the folder
// must exist and be writable, and whatever stands at the path must be a regular file (writing by
// rename would turn a device such as /dev/full into a file). Throws InputError naming `option`.
void checkOutputPath(const std::string& path, const std::string& option);

}  // namespace hcpp::cli
