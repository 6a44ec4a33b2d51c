#pragma once
// Distances between task cells and visiting-order tools shared by the GA and TSP planners.
#include <functional>
#include <random>
#include <vector>

#include "grid/task_map.h"

namespace hcpp::planner {

// Distances between a fixed list of cells: exact geodesic (obstacle-aware) for small lists, the
// octile distance for large ones, where an n x n table would not fit.
class CellDistances {
 public:
  CellDistances(const grid::TaskMap& map, std::vector<grid::Cell> cells, bool exact);
  double operator()(int a, int b) const;
  int size() const { return static_cast<int>(cells_.size()); }
  const std::vector<grid::Cell>& cells() const { return cells_; }
  bool exact() const { return exact_; }

 private:
  std::vector<grid::Cell> cells_;
  std::vector<double> table_;  // row-major n x n when exact
  bool exact_;
};

// Whether a list of `cells` cells may use exact geodesic distances: at most `limit` of them
// (tsp.exact_distance_limit), and a search of the whole map per cell (their cost) within about
// 1e8 cell visits, some 10 s. A 698 x 903 map of 1447 task cells asked for 9e8 and planned for
// minutes, uninterruptibly; octile distances order such a level in milliseconds.
bool exactDistancesAffordable(const grid::TaskMap& map, std::size_t cells, int limit);

// The same allowance for a planner that builds several lists, once per plan: tsp's re-touring
// variant orders the rest of a level again after every station trip, and on a 698 x 903 map
// those orders took 192 s of exact distances in all (1.4 s with octile ones). Lists are exact
// while the plan's total stays within the one-list allowance.
class ExactDistanceBudget {
 public:
  explicit ExactDistanceBudget(int limit) : limit_(limit) {}
  // Whether this list may be exact; if so its work is spent.
  bool spend(const grid::TaskMap& map, std::size_t cells);

 private:
  int limit_;
  double spent_ = 0.0;
};

// Length of the open path order[0] -> order[1] -> ... under `d`.
double openPathLength(const std::vector<int>& order, const CellDistances& d);

// Nearest-neighbour open path over all cells of `d`, starting at index `first`. With octile
// distances the nearest cell is searched in rings around the last one, so large lists cost about
// n log n, not n^2. When `stop` returns true the path so far is returned (fewer nodes).
std::vector<int> nearestNeighbourPath(const CellDistances& d, int first,
                                      const std::function<bool()>& stop = {});

// Improves an open path whose first node is fixed with 2-opt and Or-opt (segments of 1-3 nodes)
// over candidate lists of the `neighbours` nearest nodes, for at most `rounds` passes or until
// no move improves it, or until `stop` returns true.
void improveOpenPath(std::vector<int>& order, const CellDistances& d, int neighbours, int rounds,
                     const std::function<bool()>& stop);

}  // namespace hcpp::planner
