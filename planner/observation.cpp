#include "planner/observation.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "grid/errors.h"

namespace hcpp::planner {

void registerObservationSettings(grid::SettingsRegistry& r, ObservationSettings& s) {
  r.addChoice("observation.mode", &s.mode,
              {"auto", "full", "local_full", "local_global", "general"},
              "what the network sees: the whole map; a local crop plus the whole map; a local "
              "crop plus a pooled global view (auto: local_full up to full_map_max a side, else "
              "local_global); or general: the same inputs on every map (channels relative to "
              "the current level, an egocentric pooled view), for a model that serves any map");
  r.addInt("observation.full_map_max", &s.full_map_max, 1, 4096,
           "auto mode: maps up to this many cells a side get local_full");
  r.addInt("observation.small_local_size", &s.small_local_size, 3, 255,
           "local_full: side of the egocentric crop beside the whole map (odd)");
  r.addInt("observation.local_size", &s.local_size, 3, 255,
           "side of the egocentric local crop (odd)");
  r.addInt("observation.global_size", &s.global_size, 1, 255,
           "side of the pooled global view, in blocks (odd in mode general)");
  r.addInt("observation.global_block", &s.global_block, 1, 63,
           "general: cells per side of one block of the egocentric global view (odd)");
}

std::string ObservationShape::describe() const {
  std::string text =
      std::to_string(channels) + "x" + std::to_string(height) + "x" + std::to_string(width);
  if (global_size > 0) {
    text += " local + " + std::to_string(channels) + "x" + std::to_string(global_size) + "x" +
            std::to_string(global_size) + " global";
  }
  return text + ", " + std::to_string(scalars) + " scalars";
}

ObservationBuilder::ObservationBuilder(const grid::TaskMap& map, const ObservationSettings& s)
    : levels_(map.levels()), rows_(map.rows()), cols_(map.cols()) {
  const int longest_side = std::max(map.rows(), map.cols());
  std::string mode = s.mode;
  if (mode == "auto") mode = longest_side <= s.full_map_max ? "local_full" : "local_global";
  for (const auto& [name, size] : {std::pair<const char*, int>{"local_size", s.local_size},
                                   {"small_local_size", s.small_local_size}}) {
    if (size % 2 == 0) {
      throw InputError(std::string("observation.") + name + " " + std::to_string(size) +
                       " must be odd so the UAV sits in the centre");
    }
  }
  const int local = mode == "local_full" ? s.small_local_size : s.local_size;
  general_ = mode == "general";
  if (general_) {
    for (const auto& [name, size] : {std::pair<const char*, int>{"global_size", s.global_size},
                                     {"global_block", s.global_block}}) {
      if (size % 2 == 0) {
        throw InputError(std::string("observation.") + name + " " + std::to_string(size) +
                         " must be odd in mode general so the UAV's block sits in the centre");
      }
    }
    shape_.channels = kGeneralChannels;
    shape_.scalars = kGeneralScalars;
    shape_.height = shape_.width = local;
    shape_.global_size = s.global_size;
    global_block_ = s.global_block;
    obstacle_channel_ = 4;
    station_channel_ = 5;
    uav_channel_ = 6;
    return;
  }
  shape_.channels = levels_ + 6;
  shape_.scalars = 4 + 2 * levels_ + 5;
  obstacle_channel_ = levels_ + 2;
  station_channel_ = levels_ + 3;
  uav_channel_ = levels_ + 4;
  if (mode == "full") {
    shape_.height = map.rows();
    shape_.width = map.cols();
  } else {
    shape_.height = shape_.width = local;
    // local_full: a view as large as the map holds one cell per block, i.e. the map itself.
    shape_.global_size = mode == "local_full" ? longest_side : s.global_size;
    const int g = shape_.global_size;
    block_of_cell_.assign(static_cast<std::size_t>(rows_) * cols_, 0);
    std::vector<int> cells_per_block(static_cast<std::size_t>(g) * g, 0);
    // Block (gr, gc) holds rows [gr * rows / g, (gr + 1) * rows / g) and likewise columns; on a
    // map smaller than the view some blocks hold no cell and read 0.
    for (int gr = 0; gr < g; ++gr) {
      for (int r = gr * rows_ / g; r < (gr + 1) * rows_ / g; ++r) {
        for (int gc = 0; gc < g; ++gc) {
          for (int c = gc * cols_ / g; c < (gc + 1) * cols_ / g; ++c) {
            block_of_cell_[r * cols_ + c] = gr * g + gc;
            ++cells_per_block[gr * g + gc];
          }
        }
      }
    }
    block_weight_.resize(cells_per_block.size());
    for (std::size_t b = 0; b < cells_per_block.size(); ++b) {
      block_weight_[b] = cells_per_block[b] > 0 ? 1.0f / cells_per_block[b] : 0.0f;
    }
  }
}

void ObservationBuilder::cellChannels(const Environment& env, int index, int& primary, int& current,
                                      const ObservationFocus* focus) const {
  const grid::TaskMap& map = env.map();
  const std::uint8_t code = map.codes()[index];
  const grid::Cell c = map.cellOf(index);
  current = -1;
  if (general_) {
    if (code == grid::TaskMap::kObstacleCode) {
      primary = 4;
    } else if (code == 0 || !env.isReachable(c)) {
      primary = 3;
    } else if (env.isCovered(c)) {
      primary = 2;
    } else {
      if (code != env.currentLevel()) {
        primary = 1;
      } else if (!focus || (*focus->cells)[index] != 0) {
        primary = 0;
      } else {
        // k*'s cells outside the window read as ground with nothing to do: shown as later
        // levels' cells, a field's worth of them drew the policy out of its window (measured on
        // a real patch, docs/benchmarks.md).
        primary = 3;
      }
    }
    return;
  }
  if (code == grid::TaskMap::kObstacleCode) {
    primary = levels_ + 2;
  } else if (code == 0 || !env.isReachable(c)) {
    primary = levels_ + 1;
  } else if (env.isCovered(c)) {
    primary = levels_;
  } else {
    primary = code - 1;
    if (code == env.currentLevel()) current = levels_ + 5;
  }
}

void ObservationBuilder::fillMapChannels(const Environment& env, std::vector<float>& planes) const {
  const grid::TaskMap& map = env.map();
  const int plane = rows_ * cols_;
  planes.assign(static_cast<std::size_t>(shape_.channels) * plane, 0.0f);
  for (int i = 0; i < plane; ++i) {
    int primary = 0, current = -1;
    cellChannels(env, i, primary, current);
    planes[primary * plane + i] = 1.0f;
    if (current >= 0) planes[current * plane + i] = 1.0f;
  }
  for (grid::Cell s : map.stations()) planes[station_channel_ * plane + map.index(s)] = 1.0f;
  planes[uav_channel_ * plane + map.index(env.position())] = 1.0f;
}

namespace {

// The first four scalars of every mode: battery and payload shares, the step share of T_max and
// the share of N_max since the last cover; the rest start at 0.
void flightScalars(const Environment& env, int count, Observation& out) {
  const EnergyModel& e = env.energyModel();
  out.scalars.assign(count, 0.0f);
  out.scalars[0] = static_cast<float>(std::max(0.0, env.battery()) / e.batteryCapacity());
  out.scalars[1] =
      e.tankCapacity() > 0 ? static_cast<float>(env.payload() / e.tankCapacity()) : 0.0f;
  out.scalars[2] = static_cast<float>(std::min(1.0, double(env.steps()) / env.tMax()));
  out.scalars[3] = static_cast<float>(std::min(1.0, double(env.stepsSinceCover()) / env.nMax()));
}

}  // namespace

void ObservationBuilder::buildScalars(const Environment& env, Observation& out) const {
  flightScalars(env, shape_.scalars, out);
  for (int k = 1; k <= levels_; ++k) {
    const int total = env.reachableTaskCells(k);
    out.scalars[3 + k] = total > 0 ? static_cast<float>(double(env.remaining(k)) / total) : 0.0f;
    out.scalars[3 + levels_ + k] = env.currentLevel() == k ? 1.0f : 0.0f;
  }
  // Where the UAV is and where the nearest cell it should spray next lies: the same target the
  // distance-guidance reward (Eq. 6) measures to. Without it a network has to find the nearest
  // lit cell of the k* plane itself, which took most of a 60 000-step budget (docs/benchmarks.md).
  const grid::Cell at_cell = env.position();
  const float rows = static_cast<float>(rows_), cols = static_cast<float>(cols_);
  const int base = 4 + 2 * levels_;
  out.scalars[base] = at_cell.row / rows;
  out.scalars[base + 1] = at_cell.col / cols;
  if (env.nearestTargetIndex() >= 0) {
    const grid::Cell target = env.map().cellOf(env.nearestTargetIndex());
    out.scalars[base + 2] = (target.row - at_cell.row) / rows;
    out.scalars[base + 3] = (target.col - at_cell.col) / cols;
    out.scalars[base + 4] =
        static_cast<float>(env.nearestTaskDistance() / std::hypot(double(rows_), double(cols_)));
  }
}

void ObservationBuilder::buildGeneralScalars(const Environment& env, Observation& out,
                                             const ObservationFocus* focus) const {
  flightScalars(env, shape_.scalars, out);
  const int level = env.currentLevel();
  int left = 0, total = 0;
  for (int k = 1; k <= levels_; ++k) {
    left += env.remaining(k);
    total += env.reachableTaskCells(k);
  }
  if (focus) {
    out.scalars[4] =
        focus->total > 0 ? static_cast<float>(double(focus->remaining) / focus->total) : 0.0f;
  } else if (level > 0) {
    const int level_total = env.reachableTaskCells(level);
    out.scalars[4] =
        level_total > 0 ? static_cast<float>(double(env.remaining(level)) / level_total) : 0.0f;
  }
  out.scalars[5] = total > 0 ? static_cast<float>(double(left) / total) : 0.0f;
  out.scalars[6] = level == levels_ ? 1.0f : 0.0f;  // the last level: no later fields to reach
  // The way to the nearest cell to spray next as a unit direction, so a neighbour reads as
  // strongly as a far cell on every map, and its distance in units of the global view's side.
  const int target_index = focus ? focus->target : env.nearestTargetIndex();
  if (target_index >= 0) {
    const grid::Cell at = env.position();
    const grid::Cell target = env.map().cellOf(target_index);
    const double dr = target.row - at.row, dc = target.col - at.col;
    const double length = std::hypot(dr, dc);
    if (length > 0) {
      out.scalars[7] = static_cast<float>(dr / length);
      out.scalars[8] = static_cast<float>(dc / length);
    }
    const double span = double(shape_.global_size) * global_block_;
    const double distance = focus ? focus->target_distance : env.nearestTaskDistance();
    out.scalars[9] = static_cast<float>(std::min(1.0, distance / span));
  }
}

void ObservationBuilder::buildGeneralGlobal(const Environment& env, Observation& out,
                                            const ObservationFocus* focus) const {
  // Block (i, j) is the mean over the cells at offsets ((i - g/2) * b + d, (j - g/2) * b + e)
  // from the UAV, |d|, |e| <= b/2: an egocentric view, the same for every map size.
  const grid::TaskMap& map = env.map();
  const int g = shape_.global_size;
  const int b = global_block_;
  const int blocks = g * g;
  const float weight = 1.0f / static_cast<float>(b * b);
  const grid::Cell at = env.position();
  out.global.assign(static_cast<std::size_t>(shape_.channels) * blocks, 0.0f);
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const int block = i * g + j;
      const int row0 = at.row + (i - g / 2) * b - b / 2;
      const int col0 = at.col + (j - g / 2) * b - b / 2;
      for (int r = row0; r < row0 + b; ++r) {
        for (int c = col0; c < col0 + b; ++c) {
          const grid::Cell cell{r, c};
          if (!map.inBounds(cell)) {
            out.global[obstacle_channel_ * blocks + block] += weight;
            continue;
          }
          int primary = 0, current = -1;
          cellChannels(env, map.index(cell), primary, current, focus);
          out.global[primary * blocks + block] += weight;
          if (map.isStation(cell)) out.global[station_channel_ * blocks + block] += weight;
        }
      }
    }
  }
  out.global[uav_channel_ * blocks + (g / 2) * g + g / 2] += weight;
}

void ObservationBuilder::build(const Environment& env, Observation& out,
                               const ObservationFocus* focus) const {
  if (focus && !general_) {
    throw InputError("a focus (hierarchical planning) needs observation.mode general");
  }
  if (general_) {
    buildGeneralScalars(env, out, focus);
  } else {
    buildScalars(env, out);
  }
  if (fullMap()) {
    fillMapChannels(env, out.grid);
    out.global.clear();
    return;
  }
  // Large maps: the crop and the pooled view are read straight from the state, one pass over
  // the map for the view and none for the crop, instead of building every plane first.
  const grid::TaskMap& map = env.map();
  const int channels = shape_.channels;
  const int size = shape_.height;
  const int half = size / 2;
  const int area = size * size;
  const grid::Cell at = env.position();
  out.grid.assign(static_cast<std::size_t>(channels) * area, 0.0f);
  for (int dr = 0; dr < size; ++dr) {
    for (int dc = 0; dc < size; ++dc) {
      const grid::Cell cell{at.row - half + dr, at.col - half + dc};
      const int o = dr * size + dc;
      if (!map.inBounds(cell)) {
        out.grid[obstacle_channel_ * area + o] = 1.0f;  // off the map reads as an obstacle wall
        continue;
      }
      int primary = 0, current = -1;
      cellChannels(env, map.index(cell), primary, current, focus);
      out.grid[primary * area + o] = 1.0f;
      if (current >= 0) out.grid[current * area + o] = 1.0f;
      if (map.isStation(cell)) out.grid[station_channel_ * area + o] = 1.0f;
    }
  }
  out.grid[uav_channel_ * area + half * size + half] = 1.0f;
  if (general_) {
    buildGeneralGlobal(env, out, focus);
    return;
  }

  const int g = shape_.global_size;
  const int blocks = g * g;
  out.global.assign(static_cast<std::size_t>(channels) * blocks, 0.0f);
  for (int i = 0; i < rows_ * cols_; ++i) {
    const int block = block_of_cell_[i];
    const float w = block_weight_[block];
    int primary = 0, current = -1;
    cellChannels(env, i, primary, current);
    out.global[primary * blocks + block] += w;
    if (current >= 0) out.global[current * blocks + block] += w;
  }
  for (grid::Cell st : map.stations()) {
    const int block = block_of_cell_[map.index(st)];
    out.global[station_channel_ * blocks + block] += block_weight_[block];
  }
  const int uav_block = block_of_cell_[map.index(at)];
  out.global[uav_channel_ * blocks + uav_block] += block_weight_[uav_block];
}

}  // namespace hcpp::planner
