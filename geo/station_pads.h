#pragma once
// Where the user put the charging stations and the start. The task map keeps only their cells,
// whose centres are up to half a cell's diagonal from the pad (7.8 m at 11 m cells): missions
// take off and land on the pad itself. The taskmap builder records the pads in the map's
// metadata in the grid's CRS, so they survive a crop and the map's file formats.
#include <optional>
#include <string>
#include <vector>

#include "grid/geo_ref.h"
#include "grid/task_map.h"

namespace hcpp::geo {

inline constexpr const char* kPadsMetadataKey = "pads";

// "x y;x y;..." in the grid's CRS, millimetres kept.
std::string padsMetadataValue(const std::vector<grid::PointXY>& pads);

// Every recorded pad, in the order given (the stations, then the start). Throws InputError naming
// the key for a value that is not a list of coordinate pairs.
std::vector<grid::PointXY> padsOf(const grid::TaskMap& map);

// The first recorded pad in cell `c`, or none (a home base chosen by the builder, a map from
// an older hcpp, or a hand-written one): the cell's centre is then where the UAV lands.
// Throws InputError naming the key for a value that is not a list of coordinate pairs.
std::optional<grid::PointXY> padIn(const grid::TaskMap& map, grid::Cell c);

// padIn, unless the pad is the cell's centre (within a centimetre), where a waypoint or a line
// to the centre would be a leg of no length.
std::optional<grid::PointXY> padOffCentre(const grid::TaskMap& map, grid::Cell c);

// Where the UAV takes off from or lands on in cell `c` (grid CRS): the pad given there, else
// the cell's centre.
grid::PointXY padOrCentre(const grid::TaskMap& map, grid::Cell c);

}  // namespace hcpp::geo
