#include "geo/export_legs.h"

#include <algorithm>

#include "grid/errors.h"

namespace hcpp::geo {

namespace {

std::string cellText(grid::Cell c) {
  return "[" + std::to_string(c.row) + ", " + std::to_string(c.col) + "]";
}

LegKind kindOfStep(const grid::RouteStep& step, int segment, bool covered_in_segment) {
  if (step.event == grid::StepEvent::Repeat) return LegKind::Repeat;
  if (step.to_station || step.event == grid::StepEvent::Recharge) return LegKind::ToStation;
  if (segment == 0) return LegKind::Outbound;
  // After a recharge the UAV flies back over ground it will not spray until it reaches work.
  if (!covered_in_segment && step.event != grid::StepEvent::Cover) return LegKind::FromStation;
  return LegKind::AfterRecharge;
}

// Keeps the cells where the direction of flight changes, plus both ends.
std::vector<grid::Cell> dropCollinear(const std::vector<grid::Cell>& cells) {
  if (cells.size() <= 2) return cells;
  std::vector<grid::Cell> kept{cells.front()};
  for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
    const int in_dr = cells[i].row - cells[i - 1].row;
    const int in_dc = cells[i].col - cells[i - 1].col;
    const int out_dr = cells[i + 1].row - cells[i].row;
    const int out_dc = cells[i + 1].col - cells[i].col;
    if (in_dr != out_dr || in_dc != out_dc) kept.push_back(cells[i]);
  }
  kept.push_back(cells.back());
  return kept;
}

}  // namespace

void checkRouteFitsMap(const grid::TaskMap& map, const grid::Route& route,
                       const std::string& route_source) {
  const std::string size = std::to_string(map.rows()) + "x" + std::to_string(map.cols());
  if (!map.inBounds(route.start)) {
    throw InputError(route_source + ": route starts at " + cellText(route.start) +
                     ", outside its " + size + " task map; was it planned on another map?");
  }
  grid::Cell at = route.start;
  for (std::size_t i = 0; i < route.steps.size(); ++i) {
    const grid::RouteStep& step = route.steps[i];
    if (!map.inBounds(step.cell)) {
      throw InputError(route_source + ": step " + std::to_string(i) + " enters " +
                       cellText(step.cell) + ", outside its " + size +
                       " task map; was it planned on another map?");
    }
    if (grid::step(at, step.move) != step.cell) {
      throw InputError(route_source + ": step " + std::to_string(i) + " moves " +
                       std::string(grid::moveName(step.move)) + " from " + cellText(at) +
                       " but records " + cellText(step.cell) + "; the route file is corrupt");
    }
    at = step.cell;
  }
}

void checkRouteMatchesMap(const grid::TaskMap& map, const grid::Route& route,
                          const std::string& route_source, const std::string& map_source) {
  const std::string checksum = grid::taskMapChecksum(map);
  if (checksum != route.map_checksum) {
    throw InputError(route_source + ": task map " + map_source + " has changed since the route " +
                     "was planned (checksum " + checksum + ", route expects " + route.map_checksum +
                     "); re-plan the route on the current map");
  }
  checkRouteFitsMap(map, route, route_source);
}

int flownSegment(const grid::Route& route, std::size_t step_index) {
  const grid::RouteStep& step = route.steps[step_index];
  if (step.event == grid::StepEvent::Recharge && step_index > 0) {
    return std::min(step.segment, route.steps[step_index - 1].segment);
  }
  return step.segment;
}

const char* legKindName(LegKind kind) {
  switch (kind) {
    case LegKind::Outbound:
      return "outbound";
    case LegKind::AfterRecharge:
      return "after_recharge";
    case LegKind::Repeat:
      return "repeat";
    case LegKind::ToStation:
      return "to_station";
    case LegKind::FromStation:
      return "from_station";
  }
  return "outbound";
}

const char* legColourClass(LegKind kind, int segment) {
  if (kind == LegKind::Repeat) return "repeat";
  return segment == 0 ? "outbound" : "after_recharge";
}

std::vector<RouteLeg> splitRouteIntoLegs(const grid::TaskMap& map, const grid::Route& route,
                                         double speed_m_s, bool simplify) {
  std::vector<RouteLeg> legs;
  const double cell_m = map.geo().cell_size;
  grid::Cell at = route.start;
  double elapsed_m = 0;
  int covered_segment = -1;  // the last segment in which a cell was sprayed
  bool break_after_previous = false;
  for (std::size_t i = 0; i < route.steps.size(); ++i) {
    const grid::RouteStep& step = route.steps[i];
    const int segment = flownSegment(route, i);
    const LegKind kind = kindOfStep(step, segment, covered_segment == segment);
    const bool spray = step.event == grid::StepEvent::Cover;
    const int level = spray ? step.level : 0;
    if (spray) covered_segment = segment;
    const bool same_leg = !legs.empty() && !break_after_previous &&
                          legs.back().segment == segment && legs.back().kind == kind &&
                          legs.back().spray == spray && legs.back().level == level;
    if (!same_leg) {
      RouteLeg leg;
      leg.segment = segment;
      leg.kind = kind;
      leg.spray = spray;
      leg.level = level;
      leg.first_step = static_cast<int>(i);
      leg.start_s = elapsed_m / speed_m_s;
      leg.vertices.push_back(at);
      legs.push_back(std::move(leg));
    }
    RouteLeg& leg = legs.back();
    const double length = grid::moveLength(step.move) * cell_m;
    elapsed_m += length;
    leg.step_count += 1;
    leg.covered += spray ? 1 : 0;
    leg.repeats += step.event == grid::StepEvent::Repeat ? 1 : 0;
    leg.length_m += length;
    leg.energy += step.energy;
    leg.end_s = elapsed_m / speed_m_s;
    leg.vertices.push_back(step.cell);
    // A recharge always ends a leg, so mission files can place the stop exactly there.
    break_after_previous = step.event == grid::StepEvent::Recharge;
    if (break_after_previous) leg.recharges = 1;
    at = step.cell;
  }
  if (simplify) {
    for (RouteLeg& leg : legs) leg.vertices = dropCollinear(leg.vertices);
  }
  return legs;
}

}  // namespace hcpp::geo
