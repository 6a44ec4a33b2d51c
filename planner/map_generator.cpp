#include "planner/map_generator.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "grid/errors.h"
#include "grid/move.h"

namespace hcpp::planner {

namespace {

void checkRange(int low, int high, int floor, const std::string& name) {
  if (low < floor || high < low) {
    throw InputError(name + ": range " + std::to_string(low) + "-" + std::to_string(high) +
                     " is empty or below " + std::to_string(floor));
  }
}

// Uniform in [low, high], from the generator's own engine so the maps do not depend on the
// standard library's distributions (which differ between implementations).
int uniform(std::mt19937_64& rng, int low, int high) {
  return low + static_cast<int>(rng() % static_cast<std::uint64_t>(high - low + 1));
}

// Fields with free margins between them fill at most about 40 % of a grid.
int capacity(int rows, int cols) { return rows * cols * 2 / 5; }

struct Draft {
  int rows = 0, cols = 0;
  std::vector<int> code;  // 0 free, 1..K level, -1 obstacle, -2 station
  int& at(grid::Cell c) { return code[static_cast<std::size_t>(c.row) * cols + c.col]; }
  bool inside(grid::Cell c) const { return c.row >= 0 && c.col >= 0 && c.row < rows && c.col < cols; }
};

// Grows a blob of `size` free cells from `seed_cell`: each step adds the frontier cell with the
// most blob neighbours among a few random candidates, so fields come out compact but irregular.
std::vector<grid::Cell> growBlob(Draft& d, grid::Cell seed_cell, int size, std::mt19937_64& rng) {
  std::vector<grid::Cell> blob{seed_cell};
  std::vector<char> in(d.code.size(), 0);
  in[static_cast<std::size_t>(seed_cell.row) * d.cols + seed_cell.col] = 1;
  while (static_cast<int>(blob.size()) < size) {
    std::vector<grid::Cell> frontier;
    for (grid::Cell b : blob) {
      for (grid::Move m : {grid::Move::N, grid::Move::S, grid::Move::E, grid::Move::W}) {
        const grid::Cell n = grid::step(b, m);
        if (!d.inside(n) || d.at(n) != 0) continue;
        const std::size_t i = static_cast<std::size_t>(n.row) * d.cols + n.col;
        if (in[i]) continue;
        frontier.push_back(n);
      }
    }
    if (frontier.empty()) break;
    grid::Cell best = frontier[rng() % frontier.size()];
    int best_score = -1;
    for (int k = 0; k < 4; ++k) {
      const grid::Cell c = frontier[rng() % frontier.size()];
      int score = 0;
      for (grid::Move m : grid::kAllMoves) {
        const grid::Cell n = grid::step(c, m);
        if (d.inside(n) && in[static_cast<std::size_t>(n.row) * d.cols + n.col]) ++score;
      }
      if (score > best_score) best = c, best_score = score;
    }
    in[static_cast<std::size_t>(best.row) * d.cols + best.col] = 1;
    blob.push_back(best);
  }
  return blob;
}

// True when every task cell and station can be reached from `from` by 8-neighbour moves.
bool allReachable(const Draft& d, grid::Cell from) {
  std::vector<char> seen(d.code.size(), 0);
  std::queue<grid::Cell> queue;
  queue.push(from);
  seen[static_cast<std::size_t>(from.row) * d.cols + from.col] = 1;
  while (!queue.empty()) {
    const grid::Cell c = queue.front();
    queue.pop();
    for (grid::Move m : grid::kAllMoves) {
      const grid::Cell n = grid::step(c, m);
      if (!d.inside(n)) continue;
      const std::size_t i = static_cast<std::size_t>(n.row) * d.cols + n.col;
      if (seen[i] || d.code[i] == -1) continue;
      seen[i] = 1;
      queue.push(n);
    }
  }
  for (std::size_t i = 0; i < d.code.size(); ++i) {
    if (d.code[i] != 0 && d.code[i] != -1 && !seen[i]) return false;
  }
  return true;
}

// True when every level 1..levels has a cell in the draft.
bool hasEveryLevel(const Draft& d, int levels) {
  for (int k = 1; k <= levels; ++k) {
    if (std::count(d.code.begin(), d.code.end(), k) == 0) return false;
  }
  return true;
}

// The finished draft as a task map, labelled with what made it.
grid::TaskMap toTaskMap(const Draft& d, int levels, const std::vector<grid::Cell>& stations,
                        grid::Cell start, double cell_size, const std::string& label) {
  grid::TaskMap map(d.rows, d.cols, levels);
  map.geo().cell_size = cell_size;
  for (int r = 0; r < d.rows; ++r) {
    for (int c = 0; c < d.cols; ++c) {
      const int v = d.code[static_cast<std::size_t>(r) * d.cols + c];
      if (v > 0) map.set({r, c}, grid::CellClass::priority(v));
      if (v == -1) map.set({r, c}, grid::CellClass::obstacle());
    }
  }
  for (grid::Cell s : stations) map.addStation(s);
  map.setStart(start);
  map.metadata()["generator"] = label;
  return map;
}

}  // namespace

void checkMapGeneratorOptions(const MapGeneratorOptions& o) {
  checkRange(o.min_size, o.max_size, 3, "size");
  checkRange(o.min_levels, o.max_levels, 1, "levels");
  if (o.max_levels > 5) throw InputError("levels: at most 5");
  checkRange(o.min_task, o.max_task, 1, "task cells");
  checkRange(o.min_stations, o.max_stations, 0, "stations");
  if (o.max_extra_fields < 0 || o.max_obstacles < 0) {
    throw InputError("fields and obstacles: counts cannot be negative");
  }
  if (!o.solid && o.min_task > capacity(o.min_size, o.min_size)) {
    throw InputError("task cells: at least " + std::to_string(o.min_task) + " do not fit a " +
                     std::to_string(o.min_size) + " x " + std::to_string(o.min_size) +
                     " grid with room to fly; lower them or raise the size");
  }
}

namespace {

// Levels of a field patch: a smooth random surface (a few Gaussian bumps, as chlorophyll varies
// across a field) cut into `levels` bands of random shares.
void fillSmoothLevels(Draft& d, const std::vector<grid::Cell>& cells, int levels,
                      std::mt19937_64& rng) {
  const int bumps = uniform(rng, 3, 8);
  std::vector<double> value(cells.size(), 0.0);
  for (int b = 0; b < bumps; ++b) {
    const double row = uniform(rng, 0, d.rows - 1), col = uniform(rng, 0, d.cols - 1);
    const double width = uniform(rng, 2, std::max(3, std::max(d.rows, d.cols) / 2));
    const double height = uniform(rng, -100, 100) / 100.0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const double dr = cells[i].row - row, dc = cells[i].col - col;
      value[i] += height * std::exp(-(dr * dr + dc * dc) / (2 * width * width));
    }
  }
  std::vector<std::size_t> order(cells.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return value[a] != value[b] ? value[a] > value[b] : a < b;
  });
  // Shares of the levels: each at least a tenth of the cells.
  std::vector<int> weight(levels);
  int total = 0;
  for (int& w : weight) total += (w = uniform(rng, 1, 6));
  std::size_t next = 0;
  for (int k = 0; k < levels; ++k) {
    const double share = 0.1 + (1.0 - 0.1 * levels) * weight[k] / total;
    std::size_t count =
        k == levels - 1 ? order.size() - next : static_cast<std::size_t>(share * order.size());
    count = std::min(count, order.size() - next);
    for (std::size_t j = 0; j < count; ++j) d.at(cells[order[next + j]]) = k + 1;
    next += count;
  }
}

grid::TaskMap generateFieldPatch(const MapGeneratorOptions& o, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5851f42d4c957f2dULL);
  for (int attempt = 0;; ++attempt) {
    if (attempt == 1000) throw PlanningError("map generator: no valid field patch in 1000 draws");
    Draft d;
    d.rows = uniform(rng, o.min_size, o.max_size);
    d.cols = uniform(rng, o.min_size, o.max_size);
    d.code.assign(static_cast<std::size_t>(d.rows) * d.cols, 0);
    const int levels = uniform(rng, o.min_levels, o.max_levels);
    // Headland: one or two strips of free ground along the edges, 1-2 cells wide.
    const int first_side = uniform(rng, 0, 3);
    const int sides = uniform(rng, 1, 2);
    std::vector<char> headland(d.code.size(), 0);
    for (int s = 0; s < sides; ++s) {
      const int side = (first_side + s) % 4;
      const int width = uniform(rng, 1, 2);
      for (int r = 0; r < d.rows; ++r) {
        for (int c = 0; c < d.cols; ++c) {
          const bool in = side == 0   ? r < width
                          : side == 1 ? c >= d.cols - width
                          : side == 2 ? r >= d.rows - width
                                      : c < width;
          if (in) headland[static_cast<std::size_t>(r) * d.cols + c] = 1;
        }
      }
    }
    std::vector<grid::Cell> field, free;
    for (int r = 0; r < d.rows; ++r) {
      for (int c = 0; c < d.cols; ++c) {
        (headland[static_cast<std::size_t>(r) * d.cols + c] ? free : field).push_back({r, c});
      }
    }
    if (field.empty() || free.empty()) continue;
    fillSmoothLevels(d, field, levels, rng);
    // Obstacles inside the field (a pylon, a tree line): walls of 1-3 cells.
    const int walls = uniform(rng, 0, o.max_obstacles);
    for (int w = 0; w < walls; ++w) {
      const grid::Cell c = field[rng() % field.size()];
      const bool down = rng() % 2;
      const int length = uniform(rng, 1, 3);
      for (int k = 0; k < length; ++k) {
        const grid::Cell cell{c.row + (down ? k : 0), c.col + (down ? 0 : k)};
        if (d.inside(cell) && d.at(cell) > 0) d.at(cell) = -1;
      }
    }
    // Stations on the headland.
    std::vector<grid::Cell> stations;
    const int station_count = std::max(1, uniform(rng, o.min_stations, o.max_stations));
    for (int s = 0; s < station_count; ++s) {
      const grid::Cell c = free[rng() % free.size()];
      if (d.at(c) != 0) continue;
      d.at(c) = -2;
      stations.push_back(c);
    }
    grid::Cell start = stations.front();
    if (o.random_start) start = free[rng() % free.size()];
    if (!hasEveryLevel(d, levels) || !allReachable(d, start)) continue;
    return toTaskMap(d, levels, stations, start, o.cell_size,
                     "hcpp field patch, seed " + std::to_string(seed));
  }
}

}  // namespace

grid::TaskMap generatePaperLikeMap(const MapGeneratorOptions& o, std::uint64_t seed) {
  checkMapGeneratorOptions(o);
  if (o.solid) return generateFieldPatch(o, seed);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  // A draft that walls something off is drawn again from the same stream: still deterministic.
  for (int attempt = 0;; ++attempt) {
    if (attempt == 1000) throw PlanningError("map generator: no valid map in 1000 draws");
    Draft d;
    d.rows = uniform(rng, o.min_size, o.max_size);
    d.cols = uniform(rng, o.min_size, o.max_size);
    d.code.assign(static_cast<std::size_t>(d.rows) * d.cols, 0);
    const int levels = uniform(rng, o.min_levels, o.max_levels);
    const int most = std::min(o.max_task, capacity(d.rows, d.cols));
    const int task = uniform(rng, std::min(std::max(o.min_task, levels), most), most);
    const int fields = std::min(task, levels + uniform(rng, 0, o.max_extra_fields));

    // Stations first, so fields keep clear of them.
    std::vector<grid::Cell> stations;
    const int station_count = uniform(rng, o.min_stations, o.max_stations);
    for (int s = 0; s < station_count; ++s) {
      grid::Cell c;
      if (s == 0 && o.station_in_corner) {
        const int corner = uniform(rng, 0, 3);
        c = {corner / 2 ? d.rows - 1 : 0, corner % 2 ? d.cols - 1 : 0};
      } else {
        c = {uniform(rng, 0, d.rows - 1), uniform(rng, 0, d.cols - 1)};
      }
      if (d.at(c) != 0) continue;
      d.at(c) = -2;
      stations.push_back(c);
    }

    // Fields: one per level at least, sizes sharing the task cells; a margin of free cells
    // keeps different fields apart, as in the paper's figures (fields of one level may touch).
    std::vector<int> field_level(fields), field_size(fields, 1);
    for (int f = 0; f < fields; ++f) field_level[f] = f < levels ? f + 1 : uniform(rng, 1, levels);
    for (int extra = task - fields; extra > 0; --extra) field_size[uniform(rng, 0, fields - 1)]++;
    int placed = 0;
    for (int f = 0; f < fields; ++f) {
      grid::Cell start_cell{-1, -1};
      for (int tries = 0; tries < 200 && start_cell.row < 0; ++tries) {
        const grid::Cell c{uniform(rng, 1, d.rows - 2), uniform(rng, 1, d.cols - 2)};
        bool clear = d.at(c) == 0;
        for (grid::Move m : grid::kAllMoves) {
          const grid::Cell n = grid::step(c, m);
          clear = clear && (!d.inside(n) || d.at(n) == 0);
        }
        if (clear) start_cell = c;
      }
      if (start_cell.row < 0) continue;
      for (grid::Cell c : growBlob(d, start_cell, field_size[f], rng)) {
        d.at(c) = field_level[f];
        ++placed;
      }
    }

    // Obstacle walls: 1-3 cells in a row or column, on free cells.
    const int walls = uniform(rng, std::min(1, o.max_obstacles), o.max_obstacles);
    for (int w = 0; w < walls; ++w) {
      const grid::Cell c{uniform(rng, 0, d.rows - 1), uniform(rng, 0, d.cols - 1)};
      const bool down = rng() % 2;
      const int length = uniform(rng, 2, 3);
      for (int k = 0; k < length; ++k) {
        const grid::Cell cell{c.row + (down ? k : 0), c.col + (down ? 0 : k)};
        if (d.inside(cell) && d.at(cell) == 0) d.at(cell) = -1;
      }
    }

    grid::Cell start = stations.empty() ? grid::Cell{d.rows - 1, 0} : stations.front();
    if (o.random_start || stations.empty()) {
      std::vector<grid::Cell> free;
      for (int r = 0; r < d.rows; ++r) {
        for (int c = 0; c < d.cols; ++c) {
          if (d.at({r, c}) == 0) free.push_back({r, c});
        }
      }
      if (free.empty()) continue;
      start = free[rng() % free.size()];
    }
    if (placed < o.min_task || !hasEveryLevel(d, levels) || !allReachable(d, start)) continue;
    return toTaskMap(d, levels, stations, start, o.cell_size,
                     "hcpp paper-like map, seed " + std::to_string(seed));
  }
}

}  // namespace hcpp::planner
