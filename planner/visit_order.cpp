#include "planner/visit_order.h"

#include <algorithm>
#include <limits>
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

namespace {
// Cell visits of the distance fields: 1e8 take about 10 s on the 2-core machine (0.1 us each,
// measured on a 698 x 903 map).
constexpr double kExactWork = 1e8;
}  // namespace

bool exactDistancesAffordable(const grid::TaskMap& map, std::size_t cells, int limit) {
  return static_cast<int>(cells) <= limit &&
         static_cast<double>(cells) * map.cellCount() <= kExactWork;
}

bool ExactDistanceBudget::spend(const grid::TaskMap& map, std::size_t cells) {
  const double work = static_cast<double>(cells) * map.cellCount();
  if (static_cast<int>(cells) > limit_ || spent_ + work > kExactWork) return false;
  spent_ += work;
  return true;
}

double openPathLength(const std::vector<int>& order, const CellDistances& d) {
  double length = 0.0;
  for (std::size_t i = 1; i < order.size(); ++i) length += d(order[i - 1], order[i]);
  return length;
}

namespace {

// Checking a deadline costs a clock read: do it every this many units of work.
constexpr int kStopCheckEvery = 1024;

// The cells of a CellDistances list bucketed by position, for ring searches under the octile
// distance: a cell at Chebyshev distance r is at least r and at most sqrt(2) r away. Written by
// hand because the search must skip used cells and stop at a bound, which a k-d tree from a
// library (OpenCV's FLANN) does not offer without rebuilding.
class CellBuckets {
 public:
  explicit CellBuckets(const std::vector<grid::Cell>& cells) {
    for (const grid::Cell& c : cells) {
      row0_ = std::min(row0_, c.row);
      col0_ = std::min(col0_, c.col);
      rows_ = std::max(rows_, c.row + 1);
      cols_ = std::max(cols_, c.col + 1);
    }
    rows_ -= row0_;
    cols_ -= col0_;
    first_.assign(static_cast<std::size_t>(rows_) * cols_, -1);
    next_.assign(cells.size(), -1);
    // Several list entries may share a cell (a start on a task cell): chain them.
    for (int i = static_cast<int>(cells.size()) - 1; i >= 0; --i) {
      int& head = first_[slot(cells[i])];
      next_[i] = head;
      head = i;
    }
  }

  // Calls visit(index) for every list entry on the square ring at Chebyshev distance r.
  template <class Visit>
  void ring(grid::Cell centre, int r, Visit&& visit) const {
    const int r0 = centre.row - r, r1 = centre.row + r, c0 = centre.col - r, c1 = centre.col + r;
    auto at = [&](int row, int col) {
      if (row < row0_ || row >= row0_ + rows_ || col < col0_ || col >= col0_ + cols_) return;
      for (int i = first_[slot({row, col})]; i >= 0; i = next_[i]) visit(i);
    };
    if (r == 0) return at(centre.row, centre.col);
    for (int col = std::max(c0, col0_); col <= std::min(c1, col0_ + cols_ - 1); ++col) {
      at(r0, col);
      at(r1, col);
    }
    for (int row = std::max(r0 + 1, row0_); row <= std::min(r1 - 1, row0_ + rows_ - 1); ++row) {
      at(row, c0);
      at(row, c1);
    }
  }
  // Past this ring radius from `centre` no list entry is left.
  int maxRadius(grid::Cell centre) const {
    return std::max({centre.row - row0_, row0_ + rows_ - 1 - centre.row, centre.col - col0_,
                     col0_ + cols_ - 1 - centre.col, 0});
  }

 private:
  std::size_t slot(grid::Cell c) const {
    return static_cast<std::size_t>(c.row - row0_) * cols_ + (c.col - col0_);
  }
  int row0_ = std::numeric_limits<int>::max(), col0_ = std::numeric_limits<int>::max();
  int rows_ = 0, cols_ = 0;
  std::vector<int> first_, next_;
};

// The k nearest entries of `a` (ties by index) under the octile distance, by ring search.
std::vector<int> nearestByRings(const CellDistances& d, const CellBuckets& buckets, int a, int k) {
  std::vector<std::pair<double, int>> found;
  const grid::Cell centre = d.cells()[a];
  const int max_r = buckets.maxRadius(centre);
  for (int r = 0; r <= max_r; ++r) {
    // Entries on ring r are at least r away: once k are closer than that, none beats them.
    if (static_cast<int>(found.size()) >= k) {
      std::nth_element(found.begin(), found.begin() + (k - 1), found.end());
      if (found[k - 1].first < r) break;  // strict: a tie on ring r may have a lower index
    }
    buckets.ring(centre, r, [&](int b) {
      if (b != a) found.push_back({d(a, b), b});
    });
  }
  const std::size_t keep = std::min<std::size_t>(k, found.size());
  std::partial_sort(found.begin(), found.begin() + keep, found.end());
  std::vector<int> nearest;
  for (std::size_t i = 0; i < keep; ++i) nearest.push_back(found[i].second);
  return nearest;
}

}  // namespace

std::vector<int> nearestNeighbourPath(const CellDistances& d, int first,
                                      const std::function<bool()>& stop) {
  const int n = d.size();
  std::vector<char> used(n, 0);
  std::vector<int> order{first};
  used[first] = 1;
  if (!d.exact()) {
    const CellBuckets buckets(d.cells());
    for (int k = 1; k < n; ++k) {
      if (k % kStopCheckEvery == 0 && stop && stop()) return order;
      const int last = order.back();
      const grid::Cell centre = d.cells()[last];
      int best = -1;
      double best_d = 0.0;
      const int max_r = buckets.maxRadius(centre);
      for (int r = 0; r <= max_r; ++r) {
        if (best >= 0 && r > best_d) break;
        buckets.ring(centre, r, [&](int c) {
          if (used[c]) return;
          const double dc = d(last, c);
          if (best < 0 || dc < best_d || (dc == best_d && c < best)) {
            best = c;
            best_d = dc;
          }
        });
      }
      used[best] = 1;
      order.push_back(best);
    }
    return order;
  }
  for (int k = 1; k < n; ++k) {
    if (k % kStopCheckEvery == 0 && stop && stop()) return order;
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
  if (!d.exact() && n == d.size()) {
    const CellBuckets buckets(d.cells());
    int done = 0;
    for (int a : order) {
      if (++done % kStopCheckEvery == 0 && stop && stop()) return;
      near[a] = nearestByRings(d, buckets, a, k);
    }
  }
  for (int a : order) {
    if (!near[a].empty()) continue;
    if (stop && stop()) return;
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
      if (i % kStopCheckEvery == 0 && stop && stop()) return;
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
        if (i % kStopCheckEvery == 0 && stop && stop()) return;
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
