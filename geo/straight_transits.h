#pragma once
// Straight lines for the sprayer-off parts of a mission. A route moves cell to cell in eight
// directions, so a transit to a station or to the next field is a staircase of corners, each a
// mission waypoint. An autopilot flies a straight line between two waypoints as well as it flies
// the staircase, and a shorter one, so where the straight line crosses only flyable cells the
// corners in between are not needed.
#include <functional>
#include <optional>
#include <vector>

#include "geo/export_legs.h"
#include "grid/task_map.h"

namespace hcpp::geo {

// True when every cell whose closed square the segment a-b touches (a corner counts) is in the
// map and not an obstacle. Conservative on purpose: a line that grazes an obstacle's corner is
// not clear, though a grid route may move diagonally past it.
bool segmentIsClear(const grid::TaskMap& map, GridPoint a, GridPoint b);

// The polyline `path` (grid coordinates, sprayer off) with the corners dropped that a clear
// straight line can skip: from each kept point, the farthest later point in sight is kept next.
// The first and last points stay, every new segment is clear (segmentIsClear), and the result is
// never longer than `path` (each new segment replaces a polyline between the same two points).
std::vector<GridPoint> straightenTransit(const grid::TaskMap& map,
                                         const std::vector<GridPoint>& path);

// The way to fly the sprayer-off stretch `path` that turns least where it joins the flight:
// `before` holds the points flown before path.front() (the last ones, oldest first; empty at a
// take-off) and `after` those flown after path.back() (empty at a landing). Of the route's own
// corners, straightenTransit's lines, and those lines with the stretch's first and last straight
// runs kept (so that it leaves and joins the passes along their line), it returns the one with
// the fewest flownTurns over before + stretch + after (three points either side count), and of
// those the one with fewest points, then the shortest: flyableJoin with both switches fixed. A
// straight line alone can add a turn: a headland U-turn flown as the route's two quarter turns
// becomes three bends when the half cell to the pass's first edge is cut off.
std::vector<GridPoint> flyableTransit(const grid::TaskMap& map, const std::vector<GridPoint>& path,
                                      const std::vector<GridPoint>& before,
                                      const std::vector<GridPoint>& after);

// One end of a sprayer-off stretch, where it meets the spraying flight.
struct SprayJoin {
  // The spraying flight on that side: before the stretch, oldest first, ending at the switch
  // (the stretch's first point); after it, starting at the switch (its last point). Empty at a
  // take-off or a landing.
  std::vector<GridPoint> flight;
  // The sprayed cell whose edge the switch lies on, when the flight passes that cell's centre
  // next to the switch: the switch may then move to any point of that cell's edge, since the
  // cell is sprayed whichever way the flight leaves or enters it. Unset where a field boundary
  // placed the switch.
  std::optional<grid::Cell> cell;
};

struct JoinedTransit {
  std::vector<GridPoint> before;   // SprayJoin::flight before the stretch, its end changed
  std::vector<GridPoint> stretch;  // from the (moved) switch off to the (moved) switch on
  std::vector<GridPoint> after;    // SprayJoin::flight after it, its start changed
};

// flyableTransit with the switches at the stretch's ends free to move round their cells'
// edges: a pass may run on to its last cell's far edge and the next one start on its first
// cell's near edge, as a sprayer flies a headland turn, instead of leaving and joining through
// the corners the route's diagonal moves cut. Of every pair of switch points (the cells'
// eight edge midpoints and corners, only those `may_switch_at` accepts and from where the
// stretch's segments are clear) and flyableTransit's three shapes, it returns the one with the
// fewest flownTurns over the flight either side, then the fewest waypoints, then the shortest;
// never one longer than the route's flight between the two cells' centres, and the route's own
// switches when nothing is better. A cell's centre becomes a waypoint where the flight now
// turns there.
JoinedTransit flyableJoin(
    const grid::TaskMap& map, const std::vector<GridPoint>& path, const SprayJoin& before,
    const SprayJoin& after,
    const std::function<bool(GridPoint switch_at, grid::Cell cell)>& may_switch_at);

// The turns a UAV flies along `path` (one sortie's polyline, take-off first), counted as
// RouteMetrics::manoeuvres counts a route's: every change of heading is a turn, except that a
// change one move (at most sqrt 2 cells) after an uncounted-as-merged one, on the same side and
// 180 degrees at most together, completes a headland U-turn and is not counted again. Points on a
// straight line (spray switches on cell edges) are no turn. On the polyline of a route's own
// cell-to-cell moves it gives the route's manoeuvres; on a mission with straight transits, the
// turns the mission flies. With the total of the heading changes, which a straight transit's
// slight bends add little to.
struct FlownTurns {
  int manoeuvres = 0;
  double degrees = 0;  // every heading change, summed
};
FlownTurns flownTurns(const std::vector<GridPoint>& path);

}  // namespace hcpp::geo
