#include "planner/validator.h"

#include <cmath>
#include <sstream>

#include "planner/grid_paths.h"
#include "planner/metrics.h"

namespace hcpp::planner {

namespace {

constexpr double kTolerance = 1e-6;
constexpr double kPi = 3.14159265358979323846;

bool near(double a, double b) { return std::abs(a - b) <= kTolerance * std::max(1.0, std::abs(b)); }

// Eq. 7's deterministic part, written out again on purpose so the validator does not trust the
// environment's implementation (planner/energy_model.cpp).
struct ReplayModel {
  bool si = false;
  double capacity = 0, tank = 0, dose = 0;
  const EnergySettings* e = nullptr;
  const UavSettings* u = nullptr;
  double cell_m = 0;

  ReplayModel(const PlannerSettings& settings, double cell_size_m)
      : si(settings.energy.units == "si"), e(&settings.energy), u(&settings.uav),
        cell_m(cell_size_m) {
    capacity = si ? u->battery_wh : e->battery_capacity;
    tank = si ? (u->load_l > 0 ? u->load_l : u->tank_l) : e->payload_capacity;
    dose = si ? u->application_rate_l_ha * cell_m * cell_m / 1e4 : e->dose_per_cell;
  }

  // Physical units: the sprayer runs along the flown line from the edge where the flight enters
  // a sprayed cell to the edge where it leaves it, so a move sprays half its length for each of
  // its two cells that is sprayed (a diagonal sqrt(2) cells long); the paper's: one dose a cell.
  double litres(grid::Move m, bool left_sprayed, bool sprays) const {
    if (!si) return sprays ? dose : 0.0;
    return dose * grid::moveLength(m) * ((left_sprayed ? 0.5 : 0.0) + (sprays ? 0.5 : 0.0));
  }
  // On board before spraying the cell m enters: what m sprays, and half a diagonal out.
  double toSpray(grid::Move m, bool left_sprayed) const {
    return si ? litres(m, left_sprayed, true) + dose * 0.5 * grid::kSqrt2 : dose;
  }

  double energy(grid::Move m, double payload, bool spraying, double turn_deg) const {
    const double length = grid::moveLength(m);
    const double from = e->wind_from_deg * kPi / 180.0;
    const double east = grid::colDelta(m) / length;
    const double north = -grid::rowDelta(m) / length;
    const double headwind =
        std::max(0.0, e->wind_speed * (std::sin(from) * east + std::cos(from) * north));
    if (!si) return (e->e_base + e->k_load * payload) * length + e->k_wind * headwind * length;
    // Power (W) from the spec sheet's hover times, times the move's hours.
    const bool times = u->hover_min_empty > 0 && u->hover_min_full > 0;
    const double empty_w = times ? u->battery_wh * 60.0 / u->hover_min_empty : u->power_empty_w;
    const double full_w = times ? u->battery_wh * 60.0 / u->hover_min_full : u->power_full_w;
    const double watts =
        empty_w + (full_w - empty_w) * payload / u->tank_l + u->headwind_w_per_m_s * headwind;
    const double speed = spraying ? u->spray_speed_m_s : u->transit_speed_m_s;
    const double seconds = length * cell_m / speed + u->turn_s_per_180 * turn_deg / 180.0;
    return watts * seconds / 3600.0;
  }
};

double headingChange(int previous, grid::Move m) {
  if (previous < 0) return 0.0;
  const double a = std::abs(previous - grid::moveIndex(m)) % 8;
  return 45.0 * std::min(a, 8.0 - a);
}

}  // namespace

ValidationReport validateRoute(const grid::TaskMap& map, const grid::Route& route,
                               const PlannerSettings& settings) {
  ValidationReport report;
  auto problem = [&](std::size_t step, const std::string& what) {
    if (report.problems.size() < 20) {
      report.problems.push_back("step " + std::to_string(step) + ": " + what);
    }
  };
  const ReplayModel model(settings, map.geo().cell_size);
  // Cells the route declares uncoverable must be task cells; they are not required.
  std::vector<std::uint8_t> excluded(map.cellCount(), 0);
  for (grid::Cell c : route.unreachable) {
    if (!map.inBounds(c) || !map.isTask(c)) {
      report.problems.push_back("an 'unreachable' cell is not a task cell of the map");
    } else {
      excluded[map.index(c)] = 1;
    }
  }
  std::vector<int> remaining(map.levels() + 1, 0);
  for (int i = 0; i < map.cellCount(); ++i) {
    const grid::Cell c = map.cellOf(i);
    if (map.isTask(c) && !excluded[i]) ++remaining[map.level(c)];
  }
  auto current_level = [&] {
    for (int k = 1; k <= map.levels(); ++k) {
      if (remaining[k] > 0) return k;
    }
    return 0;
  };
  std::vector<std::uint8_t> covered(map.cellCount(), 0);

  if (route.start != map.start()) report.problems.push_back("route starts away from the map's start");
  grid::Cell position = route.start;
  double battery = route.initial_battery;
  double payload = route.initial_payload;
  if (!near(battery, model.capacity) || !near(payload, model.tank)) {
    report.problems.push_back("the route starts with another battery or tank than its settings");
  }
  const std::string units = model.si ? "si" : "cells";
  if (route.energy_units != units) {
    report.problems.push_back("the route's energy_units '" + route.energy_units +
                              "' differ from the settings' energy.units '" + units + "'");
  }
  int segment = 0;
  int heading = -1;
  bool last_sprayed = false;
  for (std::size_t i = 0; i < route.steps.size(); ++i) {
    const grid::RouteStep& s = route.steps[i];
    if (grid::step(position, s.move) != s.cell) {
      problem(i, "cell is not the neighbour reached by the move");
    }
    position = s.cell;
    if (!map.inBounds(s.cell)) {
      problem(i, "leaves the map");
      continue;
    }
    if (map.isObstacle(s.cell)) problem(i, "enters an obstacle");
    if (s.energy < 0.0) problem(i, "negative energy");
    const double turn = headingChange(heading, s.move);
    heading = grid::moveIndex(s.move);
    const double payload_before = payload;
    battery -= s.energy;
    if (battery < -kTolerance) problem(i, "battery below zero");

    const int index = map.index(s.cell);
    const int level = map.level(s.cell);
    if (s.level != level) problem(i, "reported level differs from the map");
    const int k_star = current_level();
    grid::StepEvent expected = grid::StepEvent::Transit;
    bool sprayable = false;  // a cell the UAV sprays unless the sprayer is kept off
    if (level > 0) {
      if (excluded[index]) {
        expected = grid::StepEvent::Transit;  // left out of the task: flown over as ground
      } else if (covered[index]) {
        expected = grid::StepEvent::Repeat;
      } else if (level == k_star && payload + 1e-9 >= model.toSpray(s.move, last_sprayed) &&
                 !(model.si && s.to_station)) {
        // (With physical units the flight to a station is flown with the valve closed, and so
        // is a planner's transit marked sprayer_off.)
        sprayable = true;
        expected = model.si && s.sprayer_off ? grid::StepEvent::Transit : grid::StepEvent::Cover;
      } else if (level > k_star) {
        expected = grid::StepEvent::Early;
      }
    }
    if (s.sprayer_off && !(sprayable && model.si)) {
      problem(i, "sprayer_off on a move that would spray nothing");
    }
    if (settings.energy.noise_sigma == 0.0 &&
        !near(s.energy, model.energy(s.move, payload_before,
                                     expected == grid::StepEvent::Cover, turn))) {
      problem(i, "energy differs from the energy model");
    }
    if (expected == grid::StepEvent::Cover) {
      covered[index] = 1;
      --remaining[level];
    }
    const bool sprays = expected == grid::StepEvent::Cover;
    payload = std::max(0.0, payload - model.litres(s.move, last_sprayed, sprays));
    last_sprayed = sprays;
    if (s.event == grid::StepEvent::Recharge) {
      if (!map.isStation(s.cell)) problem(i, "recharges away from a charging station");
      battery = model.capacity;
      payload = model.tank;
      last_sprayed = false;
      heading = -1;  // landed
      ++segment;
      if (expected != grid::StepEvent::Transit) problem(i, "recharge on a task cell");
    } else if (s.event != expected) {
      problem(i, std::string("event '") + grid::stepEventName(s.event) + "' but the priority rule gives '" +
                     grid::stepEventName(expected) + "'");
    }
    if (!near(s.battery, battery)) problem(i, "reported battery differs from the replay");
    if (!near(s.payload, payload)) problem(i, "reported payload differs from the replay");
    if (s.segment != segment) problem(i, "segment number differs from the recharges so far");
  }

  const grid::RouteMetrics m =
      computeMetrics(map, route.steps, route.unreachable,
                     EnergyModel(settings.energy, settings.uav, map.geo().cell_size));
  const grid::RouteMetrics& r = route.metrics;
  auto check = [&](const char* name, double reported, double recomputed) {
    if (!near(reported, recomputed)) {
      std::ostringstream out;
      out << "metric " << name << " is " << reported << ", recomputed " << recomputed;
      report.problems.push_back(out.str());
    }
  };
  check("path_length", r.path_length, m.path_length);
  check("task_cells", r.task_cells, m.task_cells);
  check("covered", r.covered, m.covered);
  check("repeats", r.repeats, m.repeats);
  check("coverage_efficiency", r.coverage_efficiency, m.coverage_efficiency);
  check("redundancy_rate", r.redundancy_rate, m.redundancy_rate);
  check("coverage_rate", r.coverage_rate, m.coverage_rate);
  check("energy_used", r.energy_used, m.energy_used);
  check("recharges", r.recharges, m.recharges);
  check("priority_violations", r.priority_violations, m.priority_violations);
  check("distance_m", r.distance_m, m.distance_m);
  check("lower_bound_gap", r.lower_bound_gap, m.lower_bound_gap);
  check("flight_time_s", r.flight_time_s, m.flight_time_s);
  check("sprayed_l", r.sprayed_l, m.sprayed_l);
  check("sorties", r.sorties, m.sorties);
  check("turns", r.turns, m.turns);
  check("turn_angle_deg", r.turn_angle_deg, m.turn_angle_deg);
  // Routes written before these metrics existed read them as -1: nothing to compare.
  if (r.passes >= 0) check("passes", r.passes, m.passes);
  if (r.manoeuvres >= 0) check("manoeuvres", r.manoeuvres, m.manoeuvres);
  if (r.transit_over_sprayed >= 0) {
    check("transit_over_sprayed", r.transit_over_sprayed, m.transit_over_sprayed);
  }
  if (m.priority_violations > 0) {
    report.problems.push_back(std::to_string(m.priority_violations) + " priority violations");
  }
  if (route.status == grid::RouteStatus::Complete && m.covered != m.task_cells) {
    report.problems.push_back("status complete but " + std::to_string(m.task_cells - m.covered) +
                              " task cells are uncovered");
  }
  return report;
}

}  // namespace hcpp::planner
