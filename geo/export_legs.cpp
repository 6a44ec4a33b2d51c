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

// Keeps the points where the direction of flight changes, plus both ends. Grid points are
// multiples of 0.5, so the cross and dot products below are exact.
std::vector<GridPoint> dropCollinear(const std::vector<GridPoint>& points) {
  if (points.size() <= 2) return points;
  std::vector<GridPoint> kept{points.front()};
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    const double in_dr = points[i].row - points[i - 1].row;
    const double in_dc = points[i].col - points[i - 1].col;
    const double out_dr = points[i + 1].row - points[i].row;
    const double out_dc = points[i + 1].col - points[i].col;
    const bool straight =
        in_dr * out_dc - in_dc * out_dr == 0 && in_dr * out_dr + in_dc * out_dc > 0;
    if (!straight) kept.push_back(points[i]);
  }
  kept.push_back(points.back());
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
    throw InputError(route_source + ": task map " + map_source +
                     " is not the one the route was planned on (another map, or that one changed "
                     "since; checksum " +
                     checksum + ", route expects " + route.map_checksum +
                     "); give the route's own task map, or re-plan on this one");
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
                                         double speed_m_s, bool simplify,
                                         const std::vector<double>& step_seconds) {
  // First which moves belong together: a leg owns the moves whose entered cells share its kind,
  // segment, spray state and level.
  std::vector<RouteLeg> legs;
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
      // A take-off (the route's start, or a station just recharged at) is a cell centre, not an
      // edge: a spraying leg starting there gets a lead-in so the valve opens on the edge.
      const bool after_takeoff = legs.empty() || break_after_previous;
      if (spray && after_takeoff) {
        RouteLeg lead_in;
        lead_in.segment = segment;
        lead_in.kind = segment == 0 ? LegKind::Outbound : LegKind::FromStation;
        lead_in.first_step = static_cast<int>(i);
        legs.push_back(lead_in);
      }
      RouteLeg leg;
      leg.segment = segment;
      leg.kind = kind;
      leg.spray = spray;
      leg.level = level;
      leg.first_step = static_cast<int>(i);
      legs.push_back(leg);
    }
    RouteLeg& leg = legs.back();
    leg.step_count += 1;
    leg.covered += spray ? 1 : 0;
    leg.repeats += step.event == grid::StepEvent::Repeat ? 1 : 0;
    // A recharge always ends a leg, so mission files can place the landing exactly there.
    break_after_previous = step.event == grid::StepEvent::Recharge;
    if (break_after_previous) leg.recharges = 1;
  }

  // Then the geometry. The boundary between two legs is the edge crossed by the first move of
  // the second, except after a landing (the station's centre); the moves either side of a
  // boundary are cut there in half.
  const double cell_m = map.geo().cell_size;
  const auto cell_before = [&](int step) {
    return step == 0 ? route.start : route.steps[step - 1].cell;
  };
  const auto move_length = [&](int step) {
    return grid::moveLength(route.steps[step].move) * cell_m;
  };
  const bool timed = step_seconds.size() == route.steps.size();
  const auto move_seconds = [&](int step) {
    return timed ? step_seconds[step] : move_length(step) / speed_m_s;
  };
  double elapsed_s = 0;
  for (std::size_t l = 0; l < legs.size(); ++l) {
    RouteLeg& leg = legs[l];
    const int first = leg.first_step;
    const int last = first + leg.step_count - 1;  // first - 1 for a lead-in
    const bool starts_on_edge = l > 0 && legs[l - 1].recharges == 0;
    const bool ends_on_edge = l + 1 < legs.size() && leg.recharges == 0;
    const int next = last + 1;  // the move that crosses the leg's far edge
    leg.start_s = elapsed_s;
    leg.vertices.push_back(starts_on_edge ? edgeBetween(cell_before(first), route.steps[first].cell)
                                          : centreOf(cell_before(first)));
    for (int s = first; s <= last; ++s) {
      const bool halved = s == first && starts_on_edge;
      leg.length_m += halved ? move_length(s) / 2 : move_length(s);
      leg.energy += halved ? route.steps[s].energy / 2 : route.steps[s].energy;
      elapsed_s += halved ? move_seconds(s) / 2 : move_seconds(s);
      leg.vertices.push_back(centreOf(route.steps[s].cell));
    }
    if (ends_on_edge) {
      leg.length_m += move_length(next) / 2;
      leg.energy += route.steps[next].energy / 2;
      elapsed_s += move_seconds(next) / 2;
      leg.vertices.push_back(edgeBetween(cell_before(next), route.steps[next].cell));
    }
    leg.end_s = elapsed_s;
  }
  if (simplify) {
    for (RouteLeg& leg : legs) leg.vertices = dropCollinear(leg.vertices);
  }
  return legs;
}

}  // namespace hcpp::geo
