#include "planner/energy_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "grid/errors.h"

namespace hcpp::planner {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

std::string swathMismatchWarning(const EnergySettings& energy, const UavSettings& uav,
                                 double cell_size_m) {
  if (energy.units != "si" || uav.swath_m <= 0 || cell_size_m <= 0) return {};
  const double ratio = uav.swath_m / cell_size_m;
  // Within 10 % of the swath either way (9.9 to 12.1 m for 11 m).
  if (std::abs(cell_size_m - uav.swath_m) <= 0.1 * uav.swath_m * (1 + 1e-9)) return {};
  char text[400];
  if (ratio > 1.0) {
    std::snprintf(text, sizeof text,
                  "cells of %g m are narrower than the %g m swath (uav.swath_m): passes one cell "
                  "apart overlap, so the ground gets %.2f x the planned dose; make the task map "
                  "at the swath (hcpp taskmap without --cell-size) or set uav.swath_m",
                  cell_size_m, uav.swath_m, ratio);
  } else {
    std::snprintf(text, sizeof text,
                  "cells of %g m are wider than the %g m swath (uav.swath_m): passes one cell "
                  "apart leave %.0f %% of each cell unsprayed; make the task map at the swath "
                  "(hcpp taskmap without --cell-size) or set uav.swath_m",
                  cell_size_m, uav.swath_m, 100.0 * (1.0 - ratio));
  }
  return text;
}

double turnDegrees(int from, grid::Move to) {
  if (from < 0) return 0.0;
  // Moves are numbered clockwise in 45-degree steps (grid/move.h): the turn is the shorter way.
  const int steps = std::abs(from - grid::moveIndex(to)) % 8;
  return 45.0 * std::min(steps, 8 - steps);
}

int turnSide(int from, grid::Move to) {
  if (from < 0) return 0;
  const int steps = (grid::moveIndex(to) - from + 8) % 8;
  if (steps == 0 || steps == 4) return 0;
  return steps < 4 ? 1 : -1;
}

EnergyModel::EnergyModel(const EnergySettings& e, const UavSettings& u, double cell_size_m)
    : physical_(e.units == "si"), cell_m_(cell_size_m) {
  const double from = e.wind_from_deg * kPi / 180.0;
  wind_east_ = e.wind_speed * std::sin(from);
  wind_north_ = e.wind_speed * std::cos(from);
  spray_speed_ = u.spray_speed_m_s;
  transit_speed_ = u.transit_speed_m_s;
  if (!physical_) {
    battery_ = e.battery_capacity;
    tank_ = e.payload_capacity;
    dose_ = e.dose_per_cell;
    reserve_ = e.safety_margin;
    base_ = e.e_base;
    load_ = e.k_load;
    wind_coef_ = e.k_wind;
    // Settings no flight can have: a bad input (exit 2), like the power checks below, and
    // refused before any planning.
    if (dose_ > tank_) {
      throw InputError("energy.dose_per_cell (" + number(dose_) +
                          ") exceeds energy.payload_capacity (" + number(tank_) +
                          "): a full tank cannot spray one cell");
    }
    return;
  }
  const bool from_times = u.hover_min_empty > 0 && u.hover_min_full > 0;
  // One flight time alone cannot set the two powers; ignoring it would plan another UAV.
  if ((u.hover_min_empty > 0) != (u.hover_min_full > 0)) {
    const bool empty_given = u.hover_min_empty > 0;
    throw InputError(std::string("uav.") + (empty_given ? "hover_min_empty" : "hover_min_full") +
                     " is set but uav." + (empty_given ? "hover_min_full" : "hover_min_empty") +
                     " is not: give both flight times from the spec sheet (then they set the "
                     "powers), or neither and set uav.power_empty_w and uav.power_full_w");
  }
  if (from_times && u.hover_min_full > u.hover_min_empty) {
    throw InputError("uav.hover_min_full (" + number(u.hover_min_full) +
                     " min) is longer than uav.hover_min_empty (" + number(u.hover_min_empty) +
                     " min); a full tank cannot make the flight longer");
  }
  if (!from_times && u.power_full_w < u.power_empty_w) {
    throw InputError("uav.power_full_w (" + number(u.power_full_w) +
                     " W) is below uav.power_empty_w (" + number(u.power_empty_w) +
                     " W); a full tank cannot need less power");
  }
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) {
    throw InputError("the task map's cell size (" + number(cell_size_m) +
                     " m) must be a positive number of metres for energy.units=si");
  }
  if (u.load_l > u.tank_l) {
    throw InputError("uav.load_l (" + number(u.load_l) +
                     " L) is more than the tank holds (uav.tank_l " + number(u.tank_l) + " L)");
  }
  battery_ = u.battery_wh;
  tank_ = u.load_l > 0 ? u.load_l : u.tank_l;  // what each sortie takes off with
  reserve_ = u.reserve;
  dose_ = u.application_rate_l_ha * cell_size_m * cell_size_m / 10000.0;
  // Power, linear in the litres on board (Eq. 7's payload term), from the spec sheet's hover
  // times. Hover power is an upper bound for forward flight at spraying speeds (translational
  // lift), so the estimate errs on the safe side.
  base_ = from_times ? u.battery_wh / (u.hover_min_empty / 60.0) : u.power_empty_w;
  const double full = from_times ? u.battery_wh / (u.hover_min_full / 60.0) : u.power_full_w;
  load_ = (full - base_) / u.tank_l;
  wind_coef_ = u.headwind_w_per_m_s;
  turn_s_per_deg_ = u.turn_s_per_180 / 180.0;
  // A take-off must be able to spray any cell, however it is entered: a diagonal in and a
  // diagonal out spray sqrt(2) doses (litresToSpray). Below that a planner could be sent round
  // stations for ever to spray a cell from the one side that fits.
  const double to_spray = litresToSpray(grid::Move::NE, false);
  if (to_spray > tank_ + 1e-12) {
    const std::string name = u.load_l > 0 ? "uav.load_l" : "uav.tank_l";
    throw InputError(name + " (" + number(tank_) + " L) is less than the " + number(to_spray) +
                     " L a sortie needs to spray one cell entered and left by diagonals (sqrt(2) "
                     "x a cell's dose of " +
                     number(dose_) + " L = uav.application_rate_l_ha " +
                     number(u.application_rate_l_ha) + " x " + number(cell_size_m) + " m x " +
                     number(cell_size_m) + " m); raise " + name +
                     ", or lower the rate or the cell size");
  }
}

double EnergyModel::headwind(grid::Move m) const {
  const double length = grid::moveLength(m);
  // Unit vector of the move in (east, north); row 0 is north.
  const double east = grid::colDelta(m) / length;
  const double north = -grid::rowDelta(m) / length;
  return std::max(0.0, wind_east_ * east + wind_north_ * north);
}

double EnergyModel::moveSeconds(grid::Move m, bool spraying, double turn_deg) const {
  const double metres = grid::moveLength(m) * cell_m_;
  return metres / (spraying ? spray_speed_ : transit_speed_) +
         (physical_ ? turn_s_per_deg_ * turn_deg : 0.0);
}

double EnergyModel::sprayLitres(grid::Move m, bool left_sprayed_cell, bool sprays) const {
  if (!physical_) return sprays ? dose_ : 0.0;
  return dose_ * grid::moveLength(m) * 0.5 * ((left_sprayed_cell ? 1 : 0) + (sprays ? 1 : 0));
}

double EnergyModel::litresToSpray(grid::Move m, bool left_sprayed_cell) const {
  if (!physical_) return dose_;
  return sprayLitres(m, left_sprayed_cell, true) + dose_ * 0.5 * grid::kSqrt2;
}

double EnergyModel::passLitres(int cells) const {
  if (cells <= 0) return 0.0;
  if (!physical_) return dose_ * cells;
  return dose_ * (cells - 1 + grid::kSqrt2);
}

double EnergyModel::moveEnergy(grid::Move m, double payload, bool spraying,
                               double turn_deg) const {
  const double t = physical_ ? moveSeconds(m, spraying, turn_deg) / 3600.0 : grid::moveLength(m);
  return (base_ + load_ * payload) * t + wind_coef_ * headwind(m) * t;
}

}  // namespace hcpp::planner
