#include "geo/sorties.h"

namespace hcpp::geo {

std::vector<SortieSummary> summarizeSorties(const grid::Route& route, double cell_size_m) {
  std::vector<SortieSummary> sorties;
  grid::Cell takeoff = route.start;
  bool in_flight = false;
  for (std::size_t i = 0; i < route.steps.size(); ++i) {
    const grid::RouteStep& step = route.steps[i];
    if (!in_flight) {
      SortieSummary sortie;
      sortie.index = static_cast<int>(sorties.size()) + 1;
      sortie.first_step = static_cast<int>(i);
      sortie.takeoff = takeoff;
      sorties.push_back(sortie);
      in_flight = true;
    }
    SortieSummary& sortie = sorties.back();
    sortie.last_step = static_cast<int>(i);
    sortie.moves += 1;
    sortie.sprayed_cells += step.event == grid::StepEvent::Cover ? 1 : 0;
    sortie.distance_m += grid::moveLength(step.move) * cell_size_m;
    sortie.energy += step.energy;
    if (step.event == grid::StepEvent::Recharge) {
      sortie.landing = step.cell;
      takeoff = step.cell;
      in_flight = false;
    }
  }
  // A physical route ends with the flight home (to_station moves that end on a station, where
  // nothing is recharged because nothing follows): that last sortie lands too.
  if (!sorties.empty() && !sorties.back().landing && route.steps.back().to_station) {
    sorties.back().landing = route.steps.back().cell;
  }
  return sorties;
}

}  // namespace hcpp::geo
