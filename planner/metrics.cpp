#include "planner/metrics.h"


namespace hcpp::planner {

grid::RouteMetrics computeMetrics(const grid::TaskMap& map,
                                  const std::vector<grid::RouteStep>& steps,
                                  const std::vector<grid::Cell>& excluded,
                                  const EnergyModel& model) {
  grid::RouteMetrics m;
  m.path_length = static_cast<int>(steps.size());
  m.task_cells = map.taskCellCount();
  // Uncovered cells per level, to detect a cover that skips a higher-priority cell.
  std::vector<int> uncovered(map.levels() + 1, 0);
  for (int i = 0; i < map.cellCount(); ++i) {
    if (map.isTask(map.cellOf(i))) ++uncovered[map.level(map.cellOf(i))];
  }
  for (grid::Cell c : excluded) {
    if (map.inBounds(c) && map.isTask(c)) --uncovered[map.level(c)];
  }
  double cells_flown = 0.0;
  int heading = -1;  // no turn on a take-off
  int pass_cells = 0;  // covering moves in the current pass; 0 outside one
  int pass_move = -1;
  for (const grid::RouteStep& s : steps) {
    if (s.event == grid::StepEvent::Cover) {
      // A pass's first cell may be entered from any side (the turn onto it); the second sets
      // the pass's heading and every later one must keep it.
      if (pass_cells > 0 && (pass_cells == 1 || grid::moveIndex(s.move) == pass_move)) {
        if (pass_cells == 1) pass_move = grid::moveIndex(s.move);
        ++pass_cells;
      } else {
        ++m.passes;
        pass_cells = 1;
      }
    } else {
      pass_cells = 0;
    }
    cells_flown += grid::moveLength(s.move);
    const double turn = turnDegrees(heading, s.move);
    if (turn > 0) {
      ++m.turns;
      m.turn_angle_deg += turn;
    }
    m.flight_time_s += model.moveSeconds(s.move, s.event == grid::StepEvent::Cover, turn);
    heading = s.event == grid::StepEvent::Recharge ? -1 : grid::moveIndex(s.move);
    m.energy_used += s.energy;
    if (!map.isFlyable(s.cell)) ++m.obstacle_entries;
    switch (s.event) {
      case grid::StepEvent::Cover: {
        ++m.covered;
        const int level = map.inBounds(s.cell) ? map.level(s.cell) : 0;
        for (int k = 1; k < level; ++k) {
          if (uncovered[k] > 0) {
            ++m.priority_violations;
            break;
          }
        }
        if (level > 0) --uncovered[level];
        break;
      }
      case grid::StepEvent::Repeat:
        ++m.repeats;
        break;
      case grid::StepEvent::Recharge:
        ++m.recharges;
        break;
      default:
        break;
    }
  }
  m.coverage_efficiency = m.path_length > 0 ? double(m.covered) / m.path_length : 0.0;
  m.redundancy_rate = m.covered > 0 ? double(m.repeats) / m.covered : 0.0;
  m.coverage_rate = m.task_cells > 0 ? double(m.covered) / m.task_cells : 0.0;
  const int transit_moves = m.path_length - m.covered;
  m.transit_over_sprayed = transit_moves > 0 ? double(m.repeats) / transit_moves : 0.0;
  m.complete = m.task_cells > 0 && m.covered == m.task_cells && m.obstacle_entries == 0;
  m.distance_m = cells_flown * map.geo().cell_size;
  m.lower_bound_gap = m.path_length - m.task_cells;
  m.sprayed_l = m.covered * model.dosePerCell();
  // Every landing ends a sortie; a route that stops in the field ends one more.
  m.sorties = m.recharges;
  if (!steps.empty() && steps.back().event != grid::StepEvent::Recharge) ++m.sorties;
  return m;
}

}  // namespace hcpp::planner
