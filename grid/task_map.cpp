#include "grid/task_map.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "grid/errors.h"

namespace hcpp::grid {

CellClass CellClass::priority(int level) {
  if (level < 1 || level > kMaxLevels) {
    throw std::invalid_argument("priority level " + std::to_string(level) + " is outside 1.." +
                                std::to_string(kMaxLevels));
  }
  return {CellKind::Priority, level};
}

int ClassCounts::task() const { return std::accumulate(per_level.begin(), per_level.end(), 0); }

TaskMap::TaskMap(int rows, int cols, int levels)
    : rows_(rows), cols_(cols), levels_(1), start_{0, 0} {
  if (rows <= 0 || cols <= 0) {
    throw std::invalid_argument("task map size " + std::to_string(rows) + "x" +
                                std::to_string(cols) + " must be positive");
  }
  codes_.assign(static_cast<std::size_t>(rows) * cols, 0);
  setLevels(levels);
}

void TaskMap::setLevels(int levels) {
  if (levels < 1 || levels > kMaxLevels) {
    throw std::invalid_argument("number of levels " + std::to_string(levels) + " is outside 1.." +
                                std::to_string(kMaxLevels));
  }
  for (std::uint8_t code : codes_) {
    if (code <= kMaxLevels && code > levels) {
      throw std::invalid_argument("cannot declare " + std::to_string(levels) +
                                  " levels: a cell has level " + std::to_string(code));
    }
  }
  levels_ = levels;
}

CellClass TaskMap::at(Cell c) const {
  if (!inBounds(c)) throw std::out_of_range("cell outside the task map");
  const std::uint8_t code = codes_[index(c)];
  if (code == kObstacleCode) return CellClass::obstacle();
  if (code == 0) return CellClass::nonTask();
  return {CellKind::Priority, code};
}

void TaskMap::set(Cell c, CellClass cls) {
  if (!inBounds(c)) throw std::out_of_range("cell outside the task map");
  std::uint8_t code = 0;
  switch (cls.kind) {
    case CellKind::NonTask:
      code = 0;
      break;
    case CellKind::Obstacle:
      code = kObstacleCode;
      break;
    case CellKind::Priority:
      if (cls.level < 1 || cls.level > levels_) {
        throw std::invalid_argument("priority level " + std::to_string(cls.level) +
                                    " is outside the map's 1.." + std::to_string(levels_));
      }
      code = static_cast<std::uint8_t>(cls.level);
      break;
  }
  if (code != 0 && (isStation(c) || (start_set_ && start_ == c))) {
    throw std::invalid_argument("the start and the charging stations must stay non-task cells");
  }
  codes_[index(c)] = code;
}

void TaskMap::addStation(Cell c) {
  if (!inBounds(c)) throw std::invalid_argument("charging station outside the task map");
  if (codes_[index(c)] != 0) throw std::invalid_argument("charging station on a non-free cell");
  if (std::find(stations_.begin(), stations_.end(), c) != stations_.end()) {
    throw std::invalid_argument("charging station listed twice");
  }
  stations_.push_back(c);
}

bool TaskMap::isStation(Cell c) const {
  return std::find(stations().begin(), stations().end(), c) != stations().end();
}

void TaskMap::setStart(Cell c) {
  if (!inBounds(c)) throw std::invalid_argument("start outside the task map");
  if (codes_[index(c)] != 0) throw std::invalid_argument("start on a task or obstacle cell");
  start_ = c;
  home_ = {c};
  start_set_ = true;
}

ClassCounts TaskMap::counts() const {
  ClassCounts counts;
  counts.per_level.assign(levels_, 0);
  for (std::uint8_t code : codes_) {
    if (code == 0) {
      ++counts.non_task;
    } else if (code == kObstacleCode) {
      ++counts.obstacle;
    } else {
      ++counts.per_level[code - 1];
    }
  }
  return counts;
}

int TaskMap::taskCellCount() const {
  return static_cast<int>(std::count_if(codes_.begin(), codes_.end(), [](std::uint8_t code) {
    return code != 0 && code != kObstacleCode;
  }));
}

void TaskMap::validate(const std::string& what) const {
  if (taskCellCount() == 0) {
    throw InputError(what + ": the task map has no task cells; nothing to plan");
  }
  if (!inBounds(start_) || codes_[index(start_)] != 0) {
    throw InputError(what + ": the start must be a non-task cell inside the map");
  }
  for (Cell s : stations_) {
    if (!inBounds(s) || codes_[index(s)] != 0) {
      throw InputError(what + ": charging stations must be non-task cells inside the map");
    }
  }
}

bool operator==(const TaskMap& a, const TaskMap& b) {
  return a.rows_ == b.rows_ && a.cols_ == b.cols_ && a.levels_ == b.levels_ &&
         a.codes_ == b.codes_ && a.stations() == b.stations() && a.start_ == b.start_ &&
         a.geo_.crs_wkt == b.geo_.crs_wkt && a.geo_.origin_x == b.geo_.origin_x &&
         a.geo_.origin_y == b.geo_.origin_y && a.geo_.cell_size == b.geo_.cell_size;
}

}  // namespace hcpp::grid
