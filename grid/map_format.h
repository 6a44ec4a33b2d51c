#pragma once
// The `.map` text format for hand-made and scenario task maps. See docs/formats.md.
//
//   cell_size 20          optional header lines `key value`, any order, before the grid
//   crs EPSG:32651
//   origin 500000 4800000
//   levels 3              declare K levels even if the highest has no cells (default: the highest
//   ..11..#               level used); then one text row per grid row:
//   .S.22.C                 . non-task   1-5 priority level   # obstacle
//                           C charging station   S start   B start on a charging station
#include <string>

#include "grid/task_map.h"

namespace hcpp::grid {

// Parses `.map` text. `source` names it in errors, which read "SOURCE:LINE:COL: problem".
// Throws InputError.
TaskMap parseMap(const std::string& text, const std::string& source);

// The canonical text of a map: headers in the order cell_size, crs, origin, levels (each only
// when it differs from the default), then the grid. parseMap(formatMap(m)) == m, and a file
// written in canonical form reads back and writes out byte for byte.
std::string formatMap(const TaskMap& map);

TaskMap readMapFile(const std::string& path);
void writeMapFile(const std::string& path, const TaskMap& map);

}  // namespace hcpp::grid
