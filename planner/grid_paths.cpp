#include "planner/grid_paths.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>

namespace hcpp::planner {

using grid::Cell;
using grid::Move;

double octileDistance(Cell a, Cell b) {
  const int dr = std::abs(a.row - b.row);
  const int dc = std::abs(a.col - b.col);
  return std::max(dr, dc) + (grid::kSqrt2 - 1.0) * std::min(dr, dc);
}

namespace {

struct QueueItem {
  double priority;
  int index;
  bool operator>(const QueueItem& o) const {
    return priority != o.priority ? priority > o.priority : index > o.index;
  }
};
using MinQueue = std::priority_queue<QueueItem, std::vector<QueueItem>, std::greater<QueueItem>>;

}  // namespace

std::vector<double> distanceField(const grid::TaskMap& map, const std::vector<Cell>& sources) {
  std::vector<double> dist(map.cellCount(), kUnreachable);
  MinQueue queue;
  for (Cell s : sources) {
    if (!map.isFlyable(s)) continue;
    dist[map.index(s)] = 0.0;
    queue.push({0.0, map.index(s)});
  }
  while (!queue.empty()) {
    const QueueItem item = queue.top();
    queue.pop();
    if (item.priority > dist[item.index]) continue;
    const Cell c = map.cellOf(item.index);
    for (Move m : grid::kAllMoves) {
      const Cell n = grid::step(c, m);
      if (!map.isFlyable(n)) continue;
      const double d = item.priority + grid::moveLength(m);
      const int ni = map.index(n);
      if (d < dist[ni]) {
        dist[ni] = d;
        queue.push({d, ni});
      }
    }
  }
  return dist;
}

std::vector<std::uint8_t> reachableFrom(const grid::TaskMap& map, Cell from) {
  std::vector<std::uint8_t> seen(map.cellCount(), 0);
  if (!map.isFlyable(from)) return seen;
  std::vector<int> stack{map.index(from)};
  seen[map.index(from)] = 1;
  while (!stack.empty()) {
    const Cell c = map.cellOf(stack.back());
    stack.pop_back();
    for (Move m : grid::kAllMoves) {
      const Cell n = grid::step(c, m);
      if (map.isFlyable(n) && !seen[map.index(n)]) {
        seen[map.index(n)] = 1;
        stack.push_back(map.index(n));
      }
    }
  }
  return seen;
}

PathFinder::PathFinder(const grid::TaskMap& map)
    : map_(map),
      g_(map.cellCount(), 0.0),
      parent_move_(map.cellCount(), -1),
      stamp_(map.cellCount(), 0) {}

std::vector<Move> PathFinder::shortestPath(Cell from, Cell to) {
  if (from == to) return {};
  if (!map_.isFlyable(from) || !map_.isFlyable(to)) {
    throw std::runtime_error("path endpoint is not a flyable cell");
  }
  ++generation_;
  // Stamps avoid clearing g_ for every query; on wrap-around, reset them once.
  if (generation_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  MinQueue open;
  const int start = map_.index(from);
  const int goal = map_.index(to);
  stamp_[start] = generation_;
  g_[start] = 0.0;
  parent_move_[start] = -1;
  open.push({octileDistance(from, to), start});
  while (!open.empty()) {
    const QueueItem item = open.top();
    open.pop();
    if (item.index == goal) break;
    const Cell c = map_.cellOf(item.index);
    const double g = g_[item.index];
    if (item.priority > g + octileDistance(c, to) + 1e-9) continue;  // stale entry
    for (Move m : grid::kAllMoves) {
      const Cell n = grid::step(c, m);
      if (!map_.isFlyable(n)) continue;
      const int ni = map_.index(n);
      const double ng = g + grid::moveLength(m);
      if (stamp_[ni] != generation_ || ng < g_[ni] - 1e-12) {
        stamp_[ni] = generation_;
        g_[ni] = ng;
        parent_move_[ni] = grid::moveIndex(m);
        open.push({ng + octileDistance(n, to), ni});
      }
    }
  }
  if (stamp_[goal] != generation_) throw std::runtime_error("no flyable path to the target cell");
  std::vector<Move> moves;
  for (int i = goal; i != start;) {
    const Move m = static_cast<Move>(parent_move_[i]);
    moves.push_back(m);
    const Cell c = map_.cellOf(i);
    i = map_.index({c.row - grid::rowDelta(m), c.col - grid::colDelta(m)});
  }
  std::reverse(moves.begin(), moves.end());
  return moves;
}

double PathFinder::pathLength(Cell from, Cell to) {
  double length = 0.0;
  for (Move m : shortestPath(from, to)) length += grid::moveLength(m);
  return length;
}

}  // namespace hcpp::planner
