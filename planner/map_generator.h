#pragma once
// Seeded generator of compact, paper-like task maps (Fu et al. 2025, Figures 5-6): a small grid
// with a few blob-shaped fields per priority level, short obstacle walls and a charging station,
// every task cell reachable. Used for the benchmark suite (sample_data/scenarios/suite/) and as
// a stream of training maps for learned planners.
#include <cstdint>

#include "grid/task_map.h"

namespace hcpp::planner {

struct MapGeneratorOptions {
  int min_size = 10, max_size = 16;     // rows and cols, each drawn from this range
  int min_levels = 2, max_levels = 3;   // priority levels K
  int min_task = 25, max_task = 60;     // task cells in all
  int max_extra_fields = 2;             // fields beyond one per level
  int max_obstacles = 3;                // obstacle walls of 2-3 cells (at least one when > 0)
  int min_stations = 1, max_stations = 1;
  bool station_in_corner = true;        // the first station in a grid corner, as in the paper
  bool random_start = false;            // false: the start is the first station
  double cell_size = 20.0;              // metres, as the scenario maps
  // A patch of a real field instead of the paper's blobs: every cell a task cell except a strip
  // of headland on one or two sides (where the station stands) and the obstacle walls, the
  // levels in smooth patches as a CCC raster gives them. The task-cell range does not apply.
  bool solid = false;
};

// Throws InputError naming the option ("size", "levels", "task cells", "stations") when the
// options are inconsistent; generatePaperLikeMap checks the same first.
void checkMapGeneratorOptions(const MapGeneratorOptions& options);

// The same options and seed give the same map. Throws InputError naming the option when the
// options are inconsistent (a range upside down, more task cells than the grid can hold).
grid::TaskMap generatePaperLikeMap(const MapGeneratorOptions& options, std::uint64_t seed);

}  // namespace hcpp::planner
