#pragma once
// Eq. 7 per move, in the paper's per-cell units or in physical ones. Both share its form:
//   e = (base + load * payload) * t + wind * headwind * t (+ noise, added by the environment),
// where t is the move's length in cells ("cells" units) or its duration in hours including the
// turn before it ("si" units: base and load in W and W per litre, so e is in Wh). The environment,
// the recharge schedule and the metrics use this; the validator writes the physics out again.
#include <string>

#include "grid/move.h"
#include "planner/settings.h"

namespace hcpp::planner {

// Heading change in degrees (0, 45, ..., 180) from move `from` to move `to`; `from` < 0 (after a
// take-off) means no turn.
double turnDegrees(int from, grid::Move to);
// The side of that change: 1 clockwise (right), -1 anticlockwise, 0 for none or a reversal.
int turnSide(int from, grid::Move to);

// What a cell size other than the spray swath does on the ground: passes fly one cell apart, so
// with cells narrower than the swath neighbouring passes overlap (each spot gets swath/cell times
// the dose), and with wider cells strips between passes go unsprayed. Empty when the two agree
// within 10 % and with the paper's units, where cells are abstract.
std::string swathMismatchWarning(const EnergySettings& energy, const UavSettings& uav,
                                 double cell_size_m);

class EnergyModel {
 public:
  // Throws InputError naming the setting when the UAV cannot fly (a full-tank flight time longer
  // than the empty one, a tank smaller than one cell's dose...).
  EnergyModel(const EnergySettings& energy, const UavSettings& uav, double cell_size_m);

  bool physical() const { return physical_; }
  double batteryCapacity() const { return battery_; }  // Wh, or the paper's energy units
  double tankCapacity() const { return tank_; }        // litres, or the paper's payload units
  double dosePerCell() const { return dose_; }
  // With physical units the sprayer runs at one rate along the flown line, and a mission opens
  // it on the edge where the flight enters a sprayed cell and closes it on the edge where it
  // leaves: each move sprays its first half if the move before it sprayed the cell it left, and
  // its second half if it sprays the cell it enters. A diagonal move is sqrt(2) cells long, so
  // it puts down more than one cell's dose (the litres and the tank a mission needs, not the
  // paper's one dose per cell, which the "cells" units keep). The litres move m sprays:
  double sprayLitres(grid::Move m, bool left_sprayed_cell, bool sprays) const;
  // What must be on board for move m to spray the cell it enters: what m sprays plus the most
  // the way out of that cell can take (half a diagonal), so the move after never runs dry.
  double litresToSpray(grid::Move m, bool left_sprayed_cell) const;
  // An upper bound on the litres a straight pass of `cells` cells takes, entered and left by
  // any moves (each end at most half a diagonal; one dose per cell with the paper's units).
  double passLitres(int cells) const;
  double reserve() const { return reserve_; }  // share of the battery kept back
  double usableBattery() const { return battery_ * (1.0 - reserve_); }

  // Energy of move m with `payload` on board after a heading change of `turn_deg`; spraying moves
  // fly at the spray speed, the others at the transit speed (both the same in "cells" units).
  double moveEnergy(grid::Move m, double payload, bool spraying, double turn_deg) const;
  // Seconds the move takes, turn included.
  double moveSeconds(grid::Move m, bool spraying, double turn_deg) const;
  // The headwind component (m/s) against move m.
  double headwind(grid::Move m) const;

 private:
  bool physical_ = false;
  double battery_ = 0, tank_ = 0, dose_ = 0, reserve_ = 0;
  // Coefficients of the form above (per cell or per hour) and the durations.
  double base_ = 0, load_ = 0, wind_coef_ = 0;
  double cell_m_ = 0, spray_speed_ = 1, transit_speed_ = 1, turn_s_per_deg_ = 0;
  double wind_east_ = 0, wind_north_ = 0;
};

}  // namespace hcpp::planner
