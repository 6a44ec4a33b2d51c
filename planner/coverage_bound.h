#pragma once
// The best coverage efficiency any complete route can reach on a map: a lower bound on the moves
// of a complete route, so researchers can tell a planner's shortfall from the map's (the paper's
// efficiencies come from its own maps; docs/benchmarks.md).
#include "grid/task_map.h"

namespace hcpp::planner {

struct CoverageBound {
  int task_cells = 0;  // reachable from the start
  int fields = 0;      // 8-connected groups of same-level task cells
  int min_moves = 0;   // no complete route from the start has fewer moves
  // How the order of visiting fields was bounded: over every order (few fields), by spanning
  // trees per level (many), or not at all (too much work: min_moves is then the task cells).
  enum class Order { Exact, SpanningTrees, NotBounded };
  Order order = Order::Exact;
  double maxEfficiency() const { return min_moves > 0 ? double(task_cells) / min_moves : 0.0; }
};

// Every move covers at most one cell, and a move between two fields covers nothing until it
// enters the second; fields are covered in priority order (all of level 1, then 2, ...). The
// bound is task cells + the fewest non-covering moves of any order of visiting the fields
// (exact over orders up to kExactFieldLimit fields, spanning trees per level beyond). Battery,
// payload and recharge trips are not counted: a route that needs recharges has more moves still.
// Task cells a full battery cannot reach and return from are counted (the environment leaves
// them out of the task), so on such maps the bound is about routes that cover them too.
// One breadth-first search per field: beyond kMaxBoundWork cells searched in all the order is
// not bounded (a large real-data map with thousands of fields would take minutes).
inline constexpr int kExactFieldLimit = 16;
inline constexpr double kMaxBoundWork = 2e8;
CoverageBound coverageBound(const grid::TaskMap& map);

}  // namespace hcpp::planner
