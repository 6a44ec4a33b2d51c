#pragma once
// A route's sorties: the flights between a take-off and the next landing. The UAV takes off at the
// route's start, lands on a station at every recharge and takes off from there again, so a route
// with n recharges has n + 1 sorties (n when it ends on its last landing). Each sortie becomes one
// mission file (ExportOptions::per_sortie) and one line of `hcpp run`'s summary.
#include <optional>
#include <vector>

#include "grid/route.h"

namespace hcpp::geo {

struct SortieSummary {
  int index = 0;       // 1-based, as in the mission file names (`<stem>.sortie-01.plan`)
  int first_step = 0;  // index into route.steps of the sortie's first move
  int last_step = 0;   // and of its last (the landing, when it ends on a station)
  grid::Cell takeoff;  // route.start, or the station the previous sortie landed on
  int moves = 0;
  int sprayed_cells = 0;              // moves whose event is Cover
  double distance_m = 0;              // diagonal moves count sqrt(2) cells
  double energy = 0;                  // the energy the steps record, in the route's units
  // The station it lands on (a recharge, or the flight home that ends a physical route); none
  // when it ends in the field.
  std::optional<grid::Cell> landing;
};

// The sorties of `route` in flight order, from its steps alone (`cell_size_m` turns moves into
// metres). Over all sorties, moves, sprayed cells, distance and energy add up to the route's
// path_length, covered, distance_m and energy_used. A route without steps has no sortie.
std::vector<SortieSummary> summarizeSorties(const grid::Route& route, double cell_size_m);

}  // namespace hcpp::geo
