#pragma once
// The task map: the grid of cell classes every pipeline stage shares (paper section 2.2, Table 1).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "grid/geo_ref.h"
#include "grid/move.h"

namespace hcpp::grid {

inline constexpr int kMaxLevels = 5;

enum class CellKind : std::uint8_t { NonTask, Priority, Obstacle };

// One cell's class. Level 1 is the highest priority; level is 0 unless kind is Priority.
struct CellClass {
  CellKind kind = CellKind::NonTask;
  int level = 0;

  static CellClass nonTask() { return {CellKind::NonTask, 0}; }
  static CellClass obstacle() { return {CellKind::Obstacle, 0}; }
  static CellClass priority(int level);  // throws std::invalid_argument outside 1..kMaxLevels
  bool isTask() const { return kind == CellKind::Priority; }
  friend bool operator==(CellClass a, CellClass b) { return a.kind == b.kind && a.level == b.level; }
};

// Per-class tallies, as `hcpp info` prints them.
struct ClassCounts {
  int non_task = 0;
  int obstacle = 0;
  std::vector<int> per_level;  // index 0 is level 1
  int task() const;
};

class TaskMap {
 public:
  // Every cell starts NonTask; start (0, 0); no stations; `levels` priority levels declared.
  TaskMap(int rows, int cols, int levels = 3);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int cellCount() const { return rows_ * cols_; }
  bool inBounds(Cell c) const { return c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_; }
  int index(Cell c) const { return c.row * cols_ + c.col; }
  Cell cellOf(int index) const { return {index / cols_, index % cols_}; }

  // Number of priority levels K (1..kMaxLevels). A level may be declared and still have no cells
  // (a classification that found none); levels above K cannot be set.
  int levels() const { return levels_; }
  void setLevels(int levels);  // throws std::invalid_argument if a cell uses a higher level

  CellClass at(Cell c) const;
  void set(Cell c, CellClass cls);  // throws std::out_of_range / std::invalid_argument
  int level(Cell c) const { return codes_[index(c)] <= kMaxLevels ? codes_[index(c)] : 0; }
  bool isTask(Cell c) const { return level(c) > 0; }
  bool isObstacle(Cell c) const { return codes_[index(c)] == kObstacleCode; }
  // In bounds and not an obstacle: a cell the UAV may fly into.
  bool isFlyable(Cell c) const { return inBounds(c) && !isObstacle(c); }

  // Charging stations are non-task cells where the UAV recharges its battery and refills payload.
  // A map given none has one at its start: the home base where the operator swaps batteries and
  // refills the tank, as spray UAVs are usually flown.
  const std::vector<Cell>& stations() const { return stations_.empty() ? home_ : stations_; }
  bool hasExplicitStations() const { return !stations_.empty(); }
  void addStation(Cell c);  // throws std::invalid_argument unless in bounds, non-task, not listed
  bool isStation(Cell c) const;

  Cell start() const { return start_; }
  void setStart(Cell c);  // throws std::invalid_argument unless in bounds and non-task

  // The neighbour reached by move m, if it is flyable.
  bool canMove(Cell from, Move m) const { return isFlyable(step(from, m)); }

  ClassCounts counts() const;
  int taskCellCount() const;
  double cellAreaM2() const { return geo_.cell_size * geo_.cell_size; }
  double hectares(int cell_count) const { return cell_count * cellAreaM2() / 10000.0; }

  GeoRef& geo() { return geo_; }
  const GeoRef& geo() const { return geo_; }

  // Free-form provenance (source file, thresholds used, ...) that GeoTIFF task maps carry along.
  std::map<std::string, std::string>& metadata() { return metadata_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

  // Raw class codes, row-major: 0 non-task, 1..5 priority level, kObstacleCode obstacle.
  static constexpr std::uint8_t kObstacleCode = 255;
  const std::vector<std::uint8_t>& codes() const { return codes_; }

  // Throws InputError (prefixed with `what`) unless the map can be planned on: at least one task
  // cell, the start in bounds and non-task, every station non-task.
  void validate(const std::string& what) const;

  friend bool operator==(const TaskMap& a, const TaskMap& b);

 private:
  int rows_;
  int cols_;
  int levels_;
  std::vector<std::uint8_t> codes_;
  std::vector<Cell> stations_;
  std::vector<Cell> home_;  // {start_}: the stations of a map that lists none
  Cell start_;
  bool start_set_ = false;  // until setStart, (0, 0) is only a placeholder
  GeoRef geo_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace hcpp::grid
