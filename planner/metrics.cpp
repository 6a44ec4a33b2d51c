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
  // The last heading change that began a manoeuvre, for merging the second half of a U-turn.
  int manoeuvre_step = -2, manoeuvre_side = 0, manoeuvre_deg = 0;
  bool manoeuvre_open = false;
  int step_index = -1;
  bool last_sprayed = false;
  for (const grid::RouteStep& s : steps) {
    ++step_index;
    const bool sprays = s.event == grid::StepEvent::Cover;
    m.sprayed_l += model.sprayLitres(s.move, last_sprayed, sprays);
    last_sprayed = sprays;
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
      // An operator counts a headland U-turn (e.g. N then W one cell later) as one turn, not
      // two: a change on the same side one move after an unmerged one, 180 degrees at most
      // together, completes it. A staircase (alternate sides) stays one turn per change.
      const int side = turnSide(heading, s.move);
      const int deg = static_cast<int>(turn);
      if (manoeuvre_open && manoeuvre_step == step_index - 1 && side != 0 &&
          side == manoeuvre_side && manoeuvre_deg + deg <= 180) {
        manoeuvre_open = false;
      } else {
        ++m.manoeuvres;
        manoeuvre_open = side != 0;
        manoeuvre_side = side;
        manoeuvre_deg = deg;
      }
      manoeuvre_step = step_index;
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
  // Every landing ends a sortie; a route that stops in the field ends one more.
  m.sorties = m.recharges;
  if (!steps.empty() && steps.back().event != grid::StepEvent::Recharge) ++m.sorties;
  return m;
}

std::vector<double> stepSeconds(const std::vector<grid::RouteStep>& steps,
                                const EnergyModel& model) {
  std::vector<double> seconds;
  seconds.reserve(steps.size());
  int heading = -1;
  for (const grid::RouteStep& s : steps) {
    seconds.push_back(
        model.moveSeconds(s.move, s.event == grid::StepEvent::Cover, turnDegrees(heading, s.move)));
    heading = s.event == grid::StepEvent::Recharge ? -1 : grid::moveIndex(s.move);
  }
  return seconds;
}

}  // namespace hcpp::planner
