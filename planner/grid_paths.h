#pragma once
// Shortest paths on the 8-connected grid of flyable cells (diagonal steps cost sqrt(2)). Moves
// may cut an obstacle's corner: the paper's action model (Table 2) only forbids entering one.
#include <limits>
#include <vector>

#include "grid/task_map.h"

namespace hcpp::planner {

inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();

// Octile distance: the exact shortest path length on an empty 8-connected grid.
double octileDistance(grid::Cell a, grid::Cell b);

// Geodesic distance from the nearest of `sources` to every cell (kUnreachable where no path).
std::vector<double> distanceField(const grid::TaskMap& map, const std::vector<grid::Cell>& sources);

// Flyable cells connected to `from` (1) or not (0), row-major.
std::vector<std::uint8_t> reachableFrom(const grid::TaskMap& map, grid::Cell from);

// A* with the octile heuristic. Returns the moves from `from` to `to`; empty when from == to.
// Throws std::runtime_error when `to` cannot be reached (callers check reachability first).
// Ties are broken by a fixed move order, so the same inputs always give the same path.
class PathFinder {
 public:
  explicit PathFinder(const grid::TaskMap& map);
  std::vector<grid::Move> shortestPath(grid::Cell from, grid::Cell to);
  // Path length (sqrt(2) per diagonal) of shortestPath.
  double pathLength(grid::Cell from, grid::Cell to);

 private:
  const grid::TaskMap& map_;
  std::vector<double> g_;
  std::vector<int> parent_move_;
  std::vector<unsigned> stamp_;
  unsigned generation_ = 0;
};

}  // namespace hcpp::planner
