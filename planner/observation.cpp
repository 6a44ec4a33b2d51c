#include "planner/observation.h"

#include <algorithm>

#include "grid/errors.h"

namespace hcpp::planner {

void registerObservationSettings(grid::SettingsRegistry& r, ObservationSettings& s) {
  r.addChoice("observation.mode", &s.mode, {"auto", "full", "local_global"},
              "what the network sees: the whole map, or a local crop plus a pooled global view");
  r.addInt("observation.full_map_max", &s.full_map_max, 1, 4096,
           "auto mode: maps up to this many cells a side are seen whole");
  r.addInt("observation.local_size", &s.local_size, 3, 255,
           "side of the egocentric local crop (odd)");
  r.addInt("observation.global_size", &s.global_size, 1, 255, "side of the pooled global view");
}

std::string ObservationShape::describe() const {
  std::string text = std::to_string(channels) + "x" + std::to_string(height) + "x" +
                     std::to_string(width);
  if (global_size > 0) {
    text += " local + " + std::to_string(channels) + "x" + std::to_string(global_size) + "x" +
            std::to_string(global_size) + " global";
  }
  return text + ", " + std::to_string(scalars) + " scalars";
}

ObservationBuilder::ObservationBuilder(const grid::TaskMap& map, const ObservationSettings& s)
    : levels_(map.levels()), rows_(map.rows()), cols_(map.cols()) {
  if (s.local_size % 2 == 0) {
    throw InputError("observation.local_size " + std::to_string(s.local_size) +
                     " must be odd so the UAV sits in the centre");
  }
  const bool full = s.mode == "full" ||
                    (s.mode == "auto" && std::max(map.rows(), map.cols()) <= s.full_map_max);
  shape_.channels = levels_ + 6;
  shape_.scalars = 4 + 2 * levels_;
  if (full) {
    shape_.height = map.rows();
    shape_.width = map.cols();
  } else {
    shape_.height = shape_.width = s.local_size;
    shape_.global_size = s.global_size;
  }
}

void ObservationBuilder::fillMapChannels(const Environment& env, std::vector<float>& planes) const {
  const grid::TaskMap& map = env.map();
  const int plane = rows_ * cols_;
  planes.assign(static_cast<std::size_t>(shape_.channels) * plane, 0.0f);
  const int k_star = env.currentLevel();
  const std::vector<std::uint8_t>& codes = map.codes();
  for (int i = 0; i < plane; ++i) {
    const grid::Cell c = map.cellOf(i);
    const std::uint8_t code = codes[i];
    if (code == grid::TaskMap::kObstacleCode) {
      planes[(levels_ + 2) * plane + i] = 1.0f;
    } else if (code == 0 || !env.isReachable(c)) {
      planes[(levels_ + 1) * plane + i] = 1.0f;
    } else if (env.isCovered(c)) {
      planes[levels_ * plane + i] = 1.0f;
    } else {
      planes[(code - 1) * plane + i] = 1.0f;
      if (code == k_star) planes[(levels_ + 5) * plane + i] = 1.0f;
    }
  }
  for (grid::Cell s : map.stations()) planes[(levels_ + 3) * plane + map.index(s)] = 1.0f;
  planes[(levels_ + 4) * plane + map.index(env.position())] = 1.0f;
}

void ObservationBuilder::build(const Environment& env, Observation& out) const {
  const EnergySettings& e = env.settings().energy;
  out.scalars.assign(shape_.scalars, 0.0f);
  out.scalars[0] = static_cast<float>(std::max(0.0, env.battery()) / e.battery_capacity);
  out.scalars[1] =
      e.payload_capacity > 0 ? static_cast<float>(env.payload() / e.payload_capacity) : 0.0f;
  out.scalars[2] = static_cast<float>(std::min(1.0, double(env.steps()) / env.tMax()));
  out.scalars[3] = static_cast<float>(std::min(1.0, double(env.stepsSinceCover()) / env.nMax()));
  for (int k = 1; k <= levels_; ++k) {
    const int total = env.reachableTaskCells(k);
    out.scalars[3 + k] = total > 0 ? static_cast<float>(double(env.remaining(k)) / total) : 0.0f;
    out.scalars[3 + levels_ + k] = env.currentLevel() == k ? 1.0f : 0.0f;
  }

  if (fullMap()) {
    fillMapChannels(env, out.grid);
    out.global.clear();
    return;
  }
  std::vector<float> planes;
  fillMapChannels(env, planes);
  const int plane = rows_ * cols_;
  const int channels = shape_.channels;

  // Local crop: off-map cells read as obstacles, so the network sees walls at the border.
  const int size = shape_.height;
  const int half = size / 2;
  const grid::Cell at = env.position();
  out.grid.assign(static_cast<std::size_t>(channels) * size * size, 0.0f);
  for (int dr = 0; dr < size; ++dr) {
    for (int dc = 0; dc < size; ++dc) {
      const int r = at.row - half + dr;
      const int c = at.col - half + dc;
      const int o = dr * size + dc;
      if (r < 0 || r >= rows_ || c < 0 || c >= cols_) {
        out.grid[(levels_ + 2) * size * size + o] = 1.0f;
        continue;
      }
      for (int ch = 0; ch < channels; ++ch) {
        out.grid[ch * size * size + o] = planes[ch * plane + r * cols_ + c];
      }
    }
  }

  // Global view: the mean of each channel over a block of map cells per global cell.
  const int g = shape_.global_size;
  out.global.assign(static_cast<std::size_t>(channels) * g * g, 0.0f);
  for (int gr = 0; gr < g; ++gr) {
    const int r0 = gr * rows_ / g, r1 = std::max(r0 + 1, (gr + 1) * rows_ / g);
    for (int gc = 0; gc < g; ++gc) {
      const int c0 = gc * cols_ / g, c1 = std::max(c0 + 1, (gc + 1) * cols_ / g);
      const float count = static_cast<float>((r1 - r0) * (c1 - c0));
      for (int ch = 0; ch < channels; ++ch) {
        float sum = 0.0f;
        for (int r = r0; r < r1 && r < rows_; ++r) {
          for (int c = c0; c < c1 && c < cols_; ++c) sum += planes[ch * plane + r * cols_ + c];
        }
        out.global[(ch * g + gr) * g + gc] = sum / count;
      }
    }
  }
}

}  // namespace hcpp::planner
