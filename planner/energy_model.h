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
