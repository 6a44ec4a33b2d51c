#include "planner/visit_order.h"

#include <algorithm>
#include <numeric>

#include "planner/grid_paths.h"

namespace hcpp::planner {

namespace {
constexpr double kImprovement = 1e-9;
}

CellDistances::CellDistances(const grid::TaskMap& map, std::vector<grid::Cell> cells, bool exact)
    : cells_(std::move(cells)), exact_(exact) {
  if (!exact_) return;
  const std::size_t n = cells_.size();
  table_.assign(n * n, 0.0);
  for (std::size_t a = 0; a < n; ++a) {
    const std::vector<double> field = distanceField(map, {cells_[a]});
    for (std::size_t b = 0; b < n; ++b) table_[a * n + b] = field[map.index(cells_[b])];
  }
}

double CellDistances::operator()(int a, int b) const {
  if (exact_) return table_[static_cast<std::size_t>(a) * cells_.size() + b];
  return octileDistance(cells_[a], cells_[b]);
}

double openPathLength(const std::vector<int>& order, const CellDistances& d) {
  double length = 0.0;
  for (std::size_t i = 1; i < order.size(); ++i) length += d(order[i - 1], order[i]);
  return length;
}

std::vector<int> nearestNeighbourPath(const CellDistances& d, int first) {
  const int n = d.size();
  std::vector<char> used(n, 0);
  std::vector<int> order{first};
  used[first] = 1;
  for (int k = 1; k < n; ++k) {
    const int last = order.back();
    int best = -1;
    double best_d = 0.0;
    for (int c = 0; c < n; ++c) {
      if (used[c]) continue;
      const double dc = d(last, c);
      if (best < 0 || dc < best_d) {
        best = c;
        best_d = dc;
      }
    }
    used[best] = 1;
    order.push_back(best);
  }
  return order;
}

void improveOpenPath(std::vector<int>& order, const CellDistances& d, int neighbours, int rounds,
                     const std::function<bool()>& stop) {
  const int n = static_cast<int>(order.size());
  if (n < 3) return;
  // Candidate lists: the k nearest nodes of each node.
  const int k = std::min(neighbours, n - 1);
  std::vector<std::vector<int>> near(d.size());
  for (int a : order) {
    std::vector<int> others;
    others.reserve(n - 1);
    for (int b : order) {
      if (b != a) others.push_back(b);
    }
    std::partial_sort(others.begin(), others.begin() + k, others.end(),
                      [&](int x, int y) { return d(a, x) != d(a, y) ? d(a, x) < d(a, y) : x < y; });
    others.resize(k);
    near[a] = std::move(others);
  }
  std::vector<int> pos(d.size(), -1);
  auto reindex = [&] {
    for (int i = 0; i < n; ++i) pos[order[i]] = i;
  };
  reindex();
  auto edge = [&](int i, int j) { return j < n ? d(order[i], order[j]) : 0.0; };

  for (int round = 0; round < rounds; ++round) {
    if (stop && stop()) return;
    bool improved = false;
    // 2-opt: reverse order[i+1..j]; edge (i, i+1) and (j, j+1) become (i, j) and (i+1, j+1).
    for (int i = 0; i < n - 1; ++i) {
      for (int c : near[order[i]]) {
        const int j = pos[c];
        if (j <= i + 1) continue;
        const double before = edge(i, i + 1) + edge(j, j + 1);
        const double after = d(order[i], order[j]) + (j + 1 < n ? d(order[i + 1], order[j + 1]) : 0.0);
        if (after < before - kImprovement) {
          std::reverse(order.begin() + i + 1, order.begin() + j + 1);
          reindex();
          improved = true;
        }
      }
    }
    // Or-opt: move a segment of 1-3 nodes (possibly reversed) next to a near node.
    for (int len = 1; len <= 3; ++len) {
      for (int i = 1; i + len <= n; ++i) {
        const int s0 = order[i];
        const int s1 = order[i + len - 1];
        const int prev = order[i - 1];
        const bool has_next = i + len < n;
        const double removed = d(prev, s0) + (has_next ? d(s1, order[i + len]) : 0.0) -
                               (has_next ? d(prev, order[i + len]) : 0.0);
        for (int c : near[s0]) {
          const int j = pos[c];
          if (j >= i - 1 && j < i + len) continue;  // inside or right before the segment
          const bool has_after = j + 1 < n;
          const int after = has_after ? order[j + 1] : -1;
          const double base = has_after ? d(c, after) : 0.0;
          const double forward = d(c, s0) + (has_after ? d(s1, after) : 0.0) - base;
          const double reversed = d(c, s1) + (has_after ? d(s0, after) : 0.0) - base;
          const double added = std::min(forward, reversed);
          if (added < removed - kImprovement) {
            std::vector<int> segment(order.begin() + i, order.begin() + i + len);
            if (reversed < forward) std::reverse(segment.begin(), segment.end());
            order.erase(order.begin() + i, order.begin() + i + len);
            const int insert_at = (j < i ? j : j - len) + 1;
            order.insert(order.begin() + insert_at, segment.begin(), segment.end());
            reindex();
            improved = true;
            break;
          }
        }
      }
    }
    if (!improved) return;
  }
}

}  // namespace hcpp::planner
