#pragma once
// A route cut into the pieces that exports draw and autopilots fly: runs of moves of one kind
// (outbound, after a recharge, repeated cells, transit to or from a station), each with the
// spray state, the level being sprayed and the energy and distance the steps used.
#include <string>
#include <vector>

#include "grid/geo_ref.h"
#include "grid/route.h"
#include "grid/task_map.h"

namespace hcpp::geo {

// Throws InputError prefixed with `route_source` unless every step of the route is one
// 8-neighbour move from the previous cell, inside the map, starting at route.start.
void checkRouteFitsMap(const grid::TaskMap& map, const grid::Route& route,
                       const std::string& route_source);

// Throws InputError unless `map` is the task map the route was planned on (same content
// checksum as route.map_checksum). `map_source` names the map file in the message.
void checkRouteMatchesMap(const grid::TaskMap& map, const grid::Route& route,
                          const std::string& route_source, const std::string& map_source);

// The segment a move is flown in. Planners number the recharging move itself with the segment it
// starts (n after the n-th recharge), but it is the last move of the flight to the station, so
// it belongs to the segment before.
int flownSegment(const grid::Route& route, std::size_t step_index);

enum class LegKind {
  Outbound,       // segment 0, before any recharge
  AfterRecharge,  // segment n >= 1
  Repeat,         // moves into already-covered cells
  ToStation,      // a leg flown to reach a charging station
  FromStation,    // after a recharge, the transit back to the first uncovered cell
};

const char* legKindName(LegKind kind);

// How a leg is coloured (the paper's three path colours): outbound yellow, after-recharge green,
// repeated red. Station transits take the colour of the segment they belong to.
const char* legColourClass(LegKind kind, int segment);

// A point in grid coordinates: `row` grows southwards and `col` eastwards, cell centres sit at
// integer coordinates, so cell (r, c) is the square [r - 0.5, r + 0.5] x [c - 0.5, c + 0.5].
// Leg ends need it because the sprayer switches where the flight crosses a cell's edge, halfway
// between two centres.
struct GridPoint {
  double row = 0;
  double col = 0;
  friend bool operator==(GridPoint a, GridPoint b) { return a.row == b.row && a.col == b.col; }
  friend bool operator!=(GridPoint a, GridPoint b) { return !(a == b); }
};

inline GridPoint centreOf(grid::Cell c) {
  return {double(c.row), double(c.col)};
}
// The point a move from `a` to its neighbour `b` crosses from one cell into the other: the middle
// of their shared edge, or their shared corner for a diagonal move.
inline GridPoint edgeBetween(grid::Cell a, grid::Cell b) {
  return {(a.row + b.row) / 2.0, (a.col + b.col) / 2.0};
}
// The point in the map's CRS (the same affine transform as GeoRef::cellCenter).
inline grid::PointXY mapPoint(const grid::GeoRef& geo, GridPoint p) {
  return {geo.origin_x + (p.col + 0.5) * geo.cell_size,
          geo.origin_y - (p.row + 0.5) * geo.cell_size};
}

struct RouteLeg {
  int segment = 0;
  LegKind kind = LegKind::Outbound;
  bool spray = false;   // true when every move of the leg sprays the cell it enters
  int level = 0;        // the priority level sprayed (0 when not spraying)
  int first_step = 0;   // index into route.steps of the first move whose cell the leg owns
  int step_count = 0;   // moves whose entered cell belongs to the leg (0 for a lead-in)
  int covered = 0;      // cells sprayed on the leg
  int repeats = 0;      // moves into already-covered cells
  int recharges = 0;    // 1 when the leg ends on a recharge
  double length_m = 0;  // flown distance between the leg's two ends
  double energy = 0;    // energy used between them (a move cut at an edge counts half each side)
  double start_s = 0;   // seconds after take-off at the cruise speed (recharge time excluded)
  double end_s = 0;
  // The flown polyline in grid coordinates, continuous from leg to leg: it starts where the
  // previous leg ended (the route's start, a station after a recharge, or the edge where the
  // flight enters the leg's first cell), passes the centres of the cells entered, and ends at
  // the edge where the flight leaves the last one (at a cell centre for the route's last leg and
  // for a landing on a station). With `simplify`, only the points where the direction changes
  // (and the two ends) are kept.
  std::vector<GridPoint> vertices;
};

// Cuts the route into legs at every change of segment, kind, spray state or level, and after
// every recharge. Leg boundaries lie on the cell edges the flight crosses, so a spraying leg
// covers exactly its cells: it starts on the edge of its first sprayed cell and ends on the edge
// of its last. The move across a boundary is split there, half its length and energy on each
// side. A spraying leg that would begin at a take-off (the route's start or a station) is
// preceded by a lead-in leg of no moves: the half move from the take-off cell's centre to the
// edge, flown with the sprayer off. With `simplify`, collinear vertices inside a leg are dropped;
// the legs themselves are unchanged. Over all legs, steps, covered, repeats, recharges, length
// and energy add up to the route's totals.
// Times: `step_seconds` (one per route step, the planner's airborne seconds of each move, turns
// included) when given, else each move's length at `speed_m_s`.
std::vector<RouteLeg> splitRouteIntoLegs(const grid::TaskMap& map, const grid::Route& route,
                                         double speed_m_s, bool simplify,
                                         const std::vector<double>& step_seconds = {});

// The task-map metadata key holding the field boundary (the AOI, in the map's CRS, as WKT) that
// the task map was built from; exports close the sprayer outside it.
inline constexpr const char* kBoundaryMetadataKey = "aoi_wkt";

// A border cell is a task cell when its centre lies in the field, so half of it may lie outside:
// spraying it whole would put spray on the neighbour's crop or the farm track. This closes the
// sprayer wherever a spraying leg is outside `boundary_wkt` (a polygon or multipolygon in the
// map's CRS): such a leg is cut where it crosses the boundary into pieces that spray inside and
// fly with the sprayer off outside. Length, energy and time are shared out by length; the
// leg's moves, covered cells and repeats stay with its first piece inside (or its first piece),
// a recharge with its last. Pieces and gaps shorter than a centimetre (rounding where the
// boundary runs along a leg) are not cut. Throws InputError when the WKT is not a polygon.
std::vector<RouteLeg> clipSprayToBoundary(const grid::TaskMap& map, const std::vector<RouteLeg>& legs,
                                          const std::string& boundary_wkt);

// splitRouteIntoLegs, then clipSprayToBoundary when `clip` is set and the map records a
// boundary (kBoundaryMetadataKey): the legs every export draws and flies.
std::vector<RouteLeg> exportLegs(const grid::TaskMap& map, const grid::Route& route,
                                 double speed_m_s, bool simplify, bool clip,
                                 const std::vector<double>& step_seconds = {});

}  // namespace hcpp::geo
