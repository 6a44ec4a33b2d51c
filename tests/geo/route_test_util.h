#pragma once
// Hand-made routes for export and render tests, until planners exist: walk a list of waypoints
// on a task map and fill in what a planner would record (events, segments, energy, metrics).
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"

namespace hcpp::testing {

// Flies straight (diagonal first, then along a row or column) from each waypoint to the next,
// starting at map.start(). Entering an uncovered cell of the current level sprays it; a covered
// task cell is a repeat; a lower-level cell before its turn is an early entry; a station
// recharges and starts the next segment. Steps after the last spray before a recharge are marked
// to_station. Every move uses `energy_per_cell` times its length.
inline grid::Route walkRoute(const grid::TaskMap& map, const std::vector<grid::Cell>& waypoints,
                             double energy_per_cell = 1.5, double battery = 100.0) {
  grid::Route route;
  route.planner = "hand";
  route.planners = {"hand"};
  route.map_path = "field.map";
  route.map_checksum = grid::taskMapChecksum(map);
  route.start = map.start();
  route.initial_battery = battery;
  route.initial_payload = 10.0;

  std::vector<int> remaining(map.levels() + 1, 0);
  for (int i = 0; i < map.cellCount(); ++i) remaining[map.level(map.cellOf(i))] += 1;
  std::set<grid::Cell> covered;
  auto current_level = [&]() {
    for (int k = 1; k <= map.levels(); ++k) {
      if (remaining[k] > 0) return k;
    }
    return 0;
  };

  grid::Cell at = map.start();
  int segment = 0;
  double charge = battery;
  double payload = route.initial_payload;
  for (grid::Cell target : waypoints) {
    while (at != target) {
      const int dr = (target.row > at.row) - (target.row < at.row);
      const int dc = (target.col > at.col) - (target.col < at.col);
      const grid::Cell next{at.row + dr, at.col + dc};
      grid::RouteStep step;
      step.move = *grid::moveBetween(at, next);
      step.cell = next;
      step.level = map.level(next);
      step.energy = energy_per_cell * grid::moveLength(step.move);
      step.segment = segment;
      charge -= step.energy;
      if (map.isStation(next)) {
        step.event = grid::StepEvent::Recharge;
        step.segment = segment + 1;  // as planner/ records it: the segment the recharge starts
        charge = battery;
        payload = route.initial_payload;
      } else if (map.isTask(next) && covered.count(next)) {
        step.event = grid::StepEvent::Repeat;
      } else if (map.isTask(next) && step.level == current_level()) {
        step.event = grid::StepEvent::Cover;
        covered.insert(next);
        remaining[step.level] -= 1;
        payload -= 0.1;
      } else if (map.isTask(next)) {
        step.event = grid::StepEvent::Early;
      } else {
        step.event = grid::StepEvent::Transit;
      }
      step.battery = charge;
      step.payload = payload;
      route.steps.push_back(step);
      if (step.event == grid::StepEvent::Recharge) {
        // Mark the flight to the station: every step since the last spray.
        for (auto it = route.steps.rbegin(); it != route.steps.rend(); ++it) {
          if (it->event == grid::StepEvent::Cover) break;
          it->to_station = true;
        }
        segment += 1;
      }
      at = next;
    }
  }

  grid::RouteMetrics& m = route.metrics;
  m.path_length = static_cast<int>(route.steps.size());
  m.task_cells = map.taskCellCount();
  m.covered = static_cast<int>(covered.size());
  for (const grid::RouteStep& s : route.steps) {
    m.repeats += s.event == grid::StepEvent::Repeat;
    m.recharges += s.event == grid::StepEvent::Recharge;
    m.energy_used += s.energy;
    m.distance_m += grid::moveLength(s.move) * map.geo().cell_size;
  }
  m.coverage_efficiency = m.path_length ? double(m.covered) / m.path_length : 0;
  m.redundancy_rate = m.covered ? double(m.repeats) / m.covered : 0;
  m.coverage_rate = m.task_cells ? double(m.covered) / m.task_cells : 0;
  m.complete = m.covered == m.task_cells;
  m.lower_bound_gap = m.path_length - m.task_cells;
  route.status = m.complete ? grid::RouteStatus::Complete : grid::RouteStatus::Incomplete;
  return route;
}

// A 10 x 10 field in UTM zone 51N (EPSG:32651) with 20 m cells: two priority levels, an
// obstacle block, one station and the start.
inline const char* kFieldMapText =
    "cell_size 20\n"
    "crs EPSG:32651\n"
    "origin 500000 4800000\n"
    "S.........\n"
    ".111......\n"
    ".111..##..\n"
    "......##..\n"
    "..2222....\n"
    "..2222...C\n"
    "..........\n"
    "..........\n"
    "..........\n"
    "..........\n";

// Sprays level 1 (a boustrophedon), flies to the station, recharges, comes back and sprays level
// 2, flying once over a covered cell on the way.
inline std::vector<grid::Cell> fieldWaypoints() {
  return {{1, 1}, {1, 3}, {2, 3}, {2, 1}, {3, 1}, {3, 5}, {4, 6},
          {5, 9}, {4, 8}, {4, 2}, {5, 2}, {5, 5}, {2, 2}};
}

// Three sorties on kFieldMapText: level 1 then the station (recharge 1), half of level 2 and back
// to the station along row 6 (recharge 2), then the rest of level 2, ending in the field.
inline std::vector<grid::Cell> twoRechargeWaypoints() {
  return {{1, 1}, {1, 3}, {2, 3}, {2, 1}, {3, 1}, {3, 5}, {4, 6}, {5, 9},
          {4, 8}, {4, 2}, {5, 2}, {6, 3}, {6, 8}, {5, 9}, {5, 3}};
}

// Whether the segment from (row0, col0) to (row1, col1), in grid coordinates (cell centres on
// integers), meets cell c's square grown by `margin` on every side (negative: shrunk), by clipping
// the segment against the square's two slabs (Liang-Barsky). An exact test, unlike sampling
// points along the segment, so it also sees a segment that only crosses a corner.
inline bool segmentMeetsCell(double row0, double col0, double row1, double col1, grid::Cell c,
                             double margin = 0) {
  double t_in = 0, t_out = 1;
  const double start[2] = {row0, col0}, delta[2] = {row1 - row0, col1 - col0};
  const double lo[2] = {c.row - 0.5 - margin, c.col - 0.5 - margin};
  const double hi[2] = {c.row + 0.5 + margin, c.col + 0.5 + margin};
  for (int axis = 0; axis < 2; ++axis) {
    if (delta[axis] == 0) {
      if (start[axis] < lo[axis] || start[axis] > hi[axis]) return false;
      continue;
    }
    double t0 = (lo[axis] - start[axis]) / delta[axis];
    double t1 = (hi[axis] - start[axis]) / delta[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
    if (t_in > t_out) return false;
  }
  return true;
}

}  // namespace hcpp::testing
