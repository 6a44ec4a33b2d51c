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
// environment's implementation.
double modelEnergy(const EnergySettings& e, grid::Move m, double payload) {
  const double length = grid::moveLength(m);
  const double from = e.wind_from_deg * kPi / 180.0;
  const double east = grid::colDelta(m) / length;
  const double north = -grid::rowDelta(m) / length;
  const double headwind = e.wind_speed * (std::sin(from) * east + std::cos(from) * north);
  return (e.e_base + e.k_load * payload) * length + e.k_wind * std::max(0.0, headwind) * length;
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
  const EnergySettings& e = settings.energy;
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
  int segment = 0;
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
    if (e.noise_sigma == 0.0 && !near(s.energy, modelEnergy(e, s.move, payload))) {
      problem(i, "energy differs from the energy model");
    }
    battery -= s.energy;
    if (battery < -kTolerance) problem(i, "battery below zero");

    const int index = map.index(s.cell);
    const int level = map.level(s.cell);
    if (s.level != level) problem(i, "reported level differs from the map");
    const int k_star = current_level();
    grid::StepEvent expected = grid::StepEvent::Transit;
    if (level > 0) {
      if (excluded[index]) {
        expected = grid::StepEvent::Transit;  // left out of the task: flown over as ground
      } else if (covered[index]) {
        expected = grid::StepEvent::Repeat;
      } else if (level == k_star && payload + 1e-9 >= e.dose_per_cell) {
        expected = grid::StepEvent::Cover;
      } else if (level > k_star) {
        expected = grid::StepEvent::Early;
      }
    }
    if (expected == grid::StepEvent::Cover) {
      covered[index] = 1;
      --remaining[level];
      payload = std::max(0.0, payload - e.dose_per_cell);
    }
    if (s.event == grid::StepEvent::Recharge) {
      if (!map.isStation(s.cell)) problem(i, "recharges away from a charging station");
      battery = e.battery_capacity;
      payload = e.payload_capacity;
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

  const grid::RouteMetrics m = computeMetrics(map, route.steps, route.unreachable);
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
