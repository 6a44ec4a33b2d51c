#pragma once
#include <string>

#include "grid/task_map.h"

namespace hcpp::cli {

// Every planner command accepts a task map in any format grid/ reads; this picks the reader.
grid::TaskMap loadTaskMap(const std::string& path);

// "map" for the text format, "geotiff" for a task-map GeoTIFF.
std::string taskMapFormatName(const std::string& path);

}  // namespace hcpp::cli
