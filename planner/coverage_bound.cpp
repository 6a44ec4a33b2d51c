#include "planner/coverage_bound.h"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

#include "grid/move.h"

namespace hcpp::planner {

namespace {

using grid::Cell;
constexpr int kFar = std::numeric_limits<int>::max() / 4;

// Moves (not path length: a diagonal is one move) from the nearest source to every cell, around
// obstacles. Breadth-first, so written here: grid_paths.h measures lengths with sqrt(2) diagonals.
std::vector<int> movesFrom(const grid::TaskMap& map, const std::vector<int>& sources) {
  std::vector<int> moves(map.cellCount(), kFar);
  std::deque<int> queue;
  for (int s : sources) {
    moves[s] = 0;
    queue.push_back(s);
  }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    for (grid::Move m : grid::kAllMoves) {
      const Cell n = grid::step(map.cellOf(i), m);
      if (!map.isFlyable(n) || moves[map.index(n)] != kFar) continue;
      moves[map.index(n)] = moves[i] + 1;
      queue.push_back(map.index(n));
    }
  }
  return moves;
}

struct Field {
  int level = 0;
  std::vector<int> cells;
};

// Same-level 8-connected groups of task cells reachable from the start (a flood fill over the
// map's level codes; planner/ does not link OpenCV for this one labelling).
std::vector<Field> reachableFields(const grid::TaskMap& map, const std::vector<int>& from_start) {
  std::vector<Field> fields;
  std::vector<std::uint8_t> seen(map.cellCount(), 0);
  for (int i = 0; i < map.cellCount(); ++i) {
    const int level = map.level(map.cellOf(i));
    if (level == 0 || seen[i] || from_start[i] == kFar) continue;
    Field field{level, {}};
    std::vector<int> stack{i};
    seen[i] = 1;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      field.cells.push_back(c);
      for (grid::Move m : grid::kAllMoves) {
        const Cell n = grid::step(map.cellOf(c), m);
        if (!map.inBounds(n) || seen[map.index(n)] || map.level(n) != level) continue;
        seen[map.index(n)] = 1;
        stack.push_back(map.index(n));
      }
    }
    fields.push_back(std::move(field));
  }
  return fields;
}

// Held-Karp over the fields, a field of level k allowed only once every field of a lower level
// is in the set. gap[0][j] is from the start, fields are 1..n.
int exactOrderCost(const std::vector<Field>& fields, const std::vector<std::vector<int>>& gap) {
  const int n = static_cast<int>(fields.size());
  std::vector<int> lower_mask(n, 0);  // fields that must come before field i
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (fields[j].level < fields[i].level) lower_mask[i] |= 1 << j;
    }
  }
  std::vector<int> best(static_cast<std::size_t>(1 << n) * n, kFar);
  for (int i = 0; i < n; ++i) {
    if (lower_mask[i] == 0) best[(1 << i) * n + i] = gap[0][i + 1];
  }
  for (int mask = 1; mask < (1 << n); ++mask) {
    for (int last = 0; last < n; ++last) {
      const int here = best[static_cast<std::size_t>(mask) * n + last];
      if (here >= kFar) continue;
      for (int next = 0; next < n; ++next) {
        if ((mask >> next) & 1 || (lower_mask[next] & mask) != lower_mask[next]) continue;
        int& slot = best[static_cast<std::size_t>(mask | (1 << next)) * n + next];
        slot = std::min(slot, here + gap[last + 1][next + 1]);
      }
    }
  }
  int cost = kFar;
  for (int last = 0; last < n; ++last) {
    cost = std::min(cost, best[static_cast<std::size_t>((1 << n) - 1) * n + last]);
  }
  return cost;
}

// Per level: the visits to its fields form a walk, which weighs at least a spanning tree of
// them; between levels, at least the closest pair; from the start, the closest first-level field.
int spanningTreeCost(const std::vector<Field>& fields,
                     const std::vector<std::vector<int>>& direct) {
  std::vector<int> levels;
  for (const Field& f : fields) levels.push_back(f.level);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  const int n = static_cast<int>(fields.size());
  int cost = kFar;
  for (int i = 0; i < n; ++i) {
    if (fields[i].level == levels.front()) cost = std::min(cost, direct[0][i + 1]);
  }
  for (std::size_t l = 0; l < levels.size(); ++l) {
    std::vector<int> members;
    for (int i = 0; i < n; ++i) {
      if (fields[i].level == levels[l]) members.push_back(i);
    }
    // Prim's algorithm on the members.
    std::vector<int> link(members.size(), kFar);
    std::vector<bool> in_tree(members.size(), false);
    link[0] = 0;
    for (std::size_t step = 0; step < members.size(); ++step) {
      std::size_t pick = members.size();
      for (std::size_t m = 0; m < members.size(); ++m) {
        if (!in_tree[m] && (pick == members.size() || link[m] < link[pick])) pick = m;
      }
      in_tree[pick] = true;
      cost += link[pick];
      for (std::size_t m = 0; m < members.size(); ++m) {
        if (!in_tree[m]) {
          link[m] = std::min(link[m], direct[members[pick] + 1][members[m] + 1]);
        }
      }
    }
    if (l + 1 < levels.size()) {
      int between = kFar;
      for (int a : members) {
        for (int b = 0; b < n; ++b) {
          if (fields[b].level == levels[l + 1]) {
            between = std::min(between, direct[a + 1][b + 1]);
          }
        }
      }
      cost += between;
    }
  }
  return cost;
}

// The covers of a route run through one level's fields (in any order, with returns), then
// cross once to the next level. Chaining gaps between two fields of a level through others of
// that level gives what the way between them costs at least when it covers cells there (a field
// of another level covers nothing on the way: its moves are already in `direct`). The crossing
// leaves from the level's last field covered, which may have been visited first earlier: the
// best chain from a field to any field of its level, then directly into the next level.
std::vector<std::vector<int>> closedGaps(const std::vector<Field>& fields,
                                         const std::vector<std::vector<int>>& direct) {
  const int nodes = static_cast<int>(fields.size()) + 1;
  const auto levelOf = [&](int node) { return node == 0 ? 0 : fields[node - 1].level; };
  std::vector<std::vector<int>> gap = direct;
  for (int k = 1; k < nodes; ++k) {
    for (int a = 1; a < nodes; ++a) {
      for (int b = 1; b < nodes; ++b) {
        if (levelOf(a) == levelOf(k) && levelOf(b) == levelOf(k)) {
          gap[a][b] = std::min(gap[a][b], gap[a][k] + gap[k][b]);
        }
      }
    }
  }
  for (int a = 1; a < nodes; ++a) {
    for (int b = 1; b < nodes; ++b) {
      if (levelOf(b) <= levelOf(a)) continue;
      for (int last = 1; last < nodes; ++last) {
        if (levelOf(last) == levelOf(a))
          gap[a][b] = std::min(gap[a][b], gap[a][last] + direct[last][b]);
      }
    }
  }
  return gap;
}

}  // namespace

CoverageBound coverageBound(const grid::TaskMap& map) {
  const std::vector<int> from_start = movesFrom(map, {map.index(map.start())});
  const std::vector<Field> fields = reachableFields(map, from_start);
  CoverageBound bound;
  bound.fields = static_cast<int>(fields.size());
  for (const Field& f : fields) bound.task_cells += static_cast<int>(f.cells.size());
  bound.min_moves = bound.task_cells;
  if (fields.empty()) return bound;
  if (double(bound.fields + 1) * map.cellCount() > kMaxBoundWork) {
    bound.order = CoverageBound::Order::NotBounded;
    return bound;
  }
  // direct[a][b]: moves from node a (0 = the start, 1.. = fields) into field b that cover
  // nothing, i.e. the fewest moves into b minus the one that enters it.
  const int nodes = bound.fields + 1;
  std::vector<std::vector<int>> direct(nodes, std::vector<int>(nodes, 0));
  for (int a = 0; a < nodes; ++a) {
    const std::vector<int> moves = a == 0 ? from_start : movesFrom(map, fields[a - 1].cells);
    for (int b = 1; b < nodes; ++b) {
      if (a == b) continue;
      int nearest = kFar;
      for (int c : fields[b - 1].cells) nearest = std::min(nearest, moves[c]);
      direct[a][b] = std::max(0, nearest - 1);
    }
  }
  const bool exact = bound.fields <= kExactFieldLimit;
  bound.order = exact ? CoverageBound::Order::Exact : CoverageBound::Order::SpanningTrees;
  // A spanning tree weighs the same on `direct` as on its closure, so only the exact order needs
  // the closure below (cubic in the fields: kept to the few fields Held-Karp takes).
  const int extra =
      exact ? exactOrderCost(fields, closedGaps(fields, direct)) : spanningTreeCost(fields, direct);
  if (extra >= kFar) throw std::logic_error("coverageBound: a reachable field has no way in");
  bound.min_moves += extra;
  return bound;
}

}  // namespace hcpp::planner
