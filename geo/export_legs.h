#pragma once
// A route cut into the pieces that exports draw and autopilots fly: runs of moves of one kind
// (outbound, after a recharge, repeated cells, transit to or from a station), each with the
// spray state, the level being sprayed and the energy and distance the steps used.
#include <string>
#include <vector>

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

struct RouteLeg {
  int segment = 0;
  LegKind kind = LegKind::Outbound;
  bool spray = false;   // true when every move of the leg sprays the cell it enters
  int level = 0;        // the priority level sprayed (0 when not spraying)
  int first_step = 0;   // index into route.steps of the leg's first move
  int step_count = 0;   // moves in the leg
  int covered = 0;      // cells sprayed on the leg
  int repeats = 0;      // moves into already-covered cells
  int recharges = 0;    // 1 when the leg ends on a recharge
  double length_m = 0;  // flown distance
  double energy = 0;    // energy used by the leg's moves
  double start_s = 0;   // seconds after take-off at the cruise speed (recharge time excluded)
  double end_s = 0;
  // Vertices in grid cells: the cell before the first move, then the cells entered. With
  // `simplify`, only the cells where the direction changes (and the two ends) are kept.
  std::vector<grid::Cell> vertices;
};

// Cuts the route into legs at every change of segment, kind, spray state or level. With
// `simplify`, collinear vertices inside a leg are dropped; the legs themselves (and so every
// spray on/off change and recharge, which always end a leg) are unchanged, and their lengths
// and energies still add up to the route's totals.
std::vector<RouteLeg> splitRouteIntoLegs(const grid::TaskMap& map, const grid::Route& route,
                                         double speed_m_s, bool simplify);

}  // namespace hcpp::geo
