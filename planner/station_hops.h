#pragma once
// Charging stations as stepping stones. A sortie reaches only what lies within range of the
// station it takes off from; a field in range of another station is reached by flying there
// (the environment recharges the UAV on any station) and taking off again, hop by hop. Without
// this a planner at station A stops short of every field only station B's range covers.
#include <vector>

#include "grid/move.h"
#include "planner/environment.h"

namespace hcpp::planner {

class StationHops {
 public:
  // Keeps a reference to `env`, whose current position and battery each question is about.
  explicit StationHops(const Environment& env);

  // The stations to land on, in order, before flying to `target`, where `direct` is the path
  // the planner would fly there from the UAV's position. Empty when no hop is needed (the flight
  // fits what is left of the battery, or the station the UAV is on or would return to serves
  // `target` with a fresh sortie) and when no chain of stations helps. The first station of a
  // chain is a hop from the UAV's base station: a caller in the air flies home first.
  std::vector<grid::Cell> before(grid::Cell target, const std::vector<grid::Move>& direct);

 private:
  int baseStation() const;
  const std::vector<float>& outbound(int station);
  bool serves(int station, grid::Cell target);

  const Environment& env_;
  std::vector<grid::Cell> stations_;
  // Per station the cheapest energy out to each cell within one battery (infinity beyond),
  // computed the first time a hop is considered: float, as there may be several field-sized maps.
  std::vector<std::vector<float>> outbound_;
  double hop_margin_ = 0.0;  // turns on a leg between stations, as two reversals
};

}  // namespace hcpp::planner
