// The conformance suite: every registered planner must give complete, validator-clean routes on
// the scenario maps and behave on awkward maps. Learned planners join this list when they exist.
#include <gtest/gtest.h>

#include <deque>
#include <random>

#include "grid/errors.h"
#include "grid/map_format.h"
#include "../planner/paper_settings.h"
#include "planner/coverage_bound.h"
#include "planner/grid_paths.h"
#include "planner/metrics.h"
#include "planner/planner.h"
#include "planner/validator.h"

namespace hcpp::planner {
namespace {

std::string scenario(const std::string& name) {
  return std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/" + name;
}

PlanResult planOn(const std::string& planner, const grid::TaskMap& map, PlannerSettings settings,
                  std::uint64_t seed = 0) {
  PlanningProblem problem;
  problem.map = &map;
  problem.settings = settings;
  problem.seed = seed;
  return makePlanner(planner)->plan(problem, StopCondition());
}

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, ScenarioMapsCompleteAndValid) {
  for (const char* name : {"two_level.map", "three_level.map"}) {
    const grid::TaskMap map = grid::readMapFile(scenario(name));
    const PlannerSettings settings = paperSettings();
    const PlanResult result = planOn(GetParam(), map, settings);
    EXPECT_EQ(result.status, PlanStatus::Complete) << name << ": " << result.message;
    const ValidationReport report = validateRoute(map, result.route, settings);
    EXPECT_TRUE(report.ok()) << name << ": " << (report.ok() ? "" : report.problems.front());
    EXPECT_EQ(result.route.metrics.covered, map.taskCellCount()) << name;
    EXPECT_EQ(result.route.metrics.priority_violations, 0) << name;
    // The scenario maps are built so that covering them needs a recharge.
    EXPECT_GE(result.route.metrics.recharges, 1) << name;
    EXPECT_GE(result.route.metrics.path_length, coverageBound(map).min_moves) << name;
  }
}

TEST_P(Conformance, SameSeedSameRoute) {
  const grid::TaskMap map = grid::readMapFile(scenario("three_level.map"));
  PlannerSettings settings = paperSettings();
  settings.energy.noise_sigma = 0.05;
  const PlanResult a = planOn(GetParam(), map, settings, 5);
  const PlanResult b = planOn(GetParam(), map, settings, 5);
  EXPECT_EQ(grid::routeToJson(a.route)["steps"], grid::routeToJson(b.route)["steps"]);
}

TEST_P(Conformance, WalledOffCellsAreReportedNotHung) {
  const grid::TaskMap map = grid::parseMap(
      "B.1..###\n"
      "..1..#2#\n"
      ".22..###\n",
      "walled.map");
  const PlannerSettings settings = paperSettings();
  const PlanResult result = planOn(GetParam(), map, settings);
  EXPECT_EQ(result.status, PlanStatus::Incomplete);
  ASSERT_EQ(result.route.unreachable.size(), 1u);
  EXPECT_EQ(result.route.unreachable[0], (grid::Cell{1, 6}));
  EXPECT_EQ(result.route.metrics.covered, 4);
  EXPECT_TRUE(validateRoute(map, result.route, settings).ok());
}

TEST_P(Conformance, FarFieldsAreReachedStationToStation) {
  // The field is in range of the station at (0, 40) only, off the straight way from the start:
  // flying at it from the start, the UAV must turn back to the start before the far station is
  // nearer. It gets there by landing on that station first.
  std::string text;
  for (int r = 0; r < 20; ++r) {
    std::string row(45, '.');
    if (r == 0) row[0] = 'B', row[40] = 'C';
    if (r >= 14 && r <= 16) row.replace(34, 3, "111");
    text += row + "\n";
  }
  const grid::TaskMap map = grid::parseMap(text, "hops.map");
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 100;
  const PlanResult result = planOn(GetParam(), map, settings);
  EXPECT_EQ(result.status, PlanStatus::Complete) << result.message;
  EXPECT_EQ(result.route.metrics.covered, 9);
  EXPECT_GE(result.route.metrics.recharges, 1);
  const ValidationReport report = validateRoute(map, result.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
}

TEST_P(Conformance, WindAndNoiseStillGiveValidRoutes) {
  const grid::TaskMap map = grid::readMapFile(scenario("two_level.map"));
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 80;  // so the headwind leaves every cell in range
  settings.energy.wind_speed = 2;
  settings.energy.wind_from_deg = 225;
  settings.energy.noise_sigma = 0.1;
  const PlanResult result = planOn(GetParam(), map, settings, 3);
  EXPECT_EQ(result.status, PlanStatus::Complete) << result.message;
  const ValidationReport report = validateRoute(map, result.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, Conformance, ::testing::ValuesIn(plannerNames()),
                         [](const auto& info) { return info.param; });

TEST(Validator, CatchesTamperedRoutes) {
  const grid::TaskMap map = grid::readMapFile(scenario("two_level.map"));
  const PlannerSettings settings = paperSettings();
  const grid::Route good = planOn("astar", map, settings).route;
  ASSERT_TRUE(validateRoute(map, good, settings).ok());

  grid::Route jump = good;
  jump.steps[3].cell.col += 2;
  EXPECT_FALSE(validateRoute(map, jump, settings).ok());

  grid::Route metrics = good;
  metrics.metrics.covered += 1;
  EXPECT_FALSE(validateRoute(map, metrics, settings).ok());

  grid::Route energy = good;
  energy.steps[0].energy *= 0.5;
  EXPECT_FALSE(validateRoute(map, energy, settings).ok());

  grid::Route recharge = good;
  recharge.steps[0].event = grid::StepEvent::Recharge;
  EXPECT_FALSE(validateRoute(map, recharge, settings).ok());
}

TEST(Validator, FlagsPriorityViolations) {
  const grid::TaskMap map = grid::parseMap("S21\n", "p.map");
  grid::Route route;
  route.start = map.start();
  PlannerSettings settings = paperSettings();
  route.initial_battery = settings.energy.battery_capacity;
  route.initial_payload = settings.energy.payload_capacity;
  grid::RouteStep step;
  step.move = grid::Move::E;
  step.cell = {0, 1};
  step.event = grid::StepEvent::Cover;  // level 2 sprayed while level 1 is open
  step.level = 2;
  route.steps.push_back(step);
  route.energy_units = "cells";
  route.metrics = computeMetrics(map, route.steps, {},
                                 EnergyModel(settings.energy, settings.uav, map.geo().cell_size));
  EXPECT_EQ(route.metrics.priority_violations, 1);
  EXPECT_FALSE(validateRoute(map, route, settings).ok());
}

TEST(Planners, UnknownNameIsAnInputError) {
  EXPECT_THROW(makePlanner("dijkstra"), InputError);
}

TEST(Planners, TspIsNoWorseThanAstarOnTheScenarios) {
  for (const char* name : {"two_level.map", "three_level.map"}) {
    const grid::TaskMap map = grid::readMapFile(scenario(name));
    const PlannerSettings settings = paperSettings();
    EXPECT_LE(planOn("tsp", map, settings).route.metrics.path_length,
              planOn("astar", map, settings).route.metrics.path_length)
        << name;
  }
}

}  // namespace
}  // namespace hcpp::planner

namespace hcpp::planner {
namespace {

grid::TaskMap mapFrom(const std::vector<std::string>& rows, int levels) {
  grid::TaskMap map(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()), levels);
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) {
      const char ch = rows[r][c];
      if (ch == '#') map.set({r, c}, grid::CellClass::obstacle());
      if (ch >= '1' && ch <= '9') map.set({r, c}, grid::CellClass::priority(ch - '0'));
    }
  }
  return map;
}

// Worked by hand: start (0, 0); level 1 is the lone cell at column 6, level 2 the pair at
// columns 2-3. Priority order forces 0 -> 6 (5 empty moves, the 6th covers) -> 3 (2 empty moves,
// the 3rd covers) -> 2: 10 moves for 3 cells; the unordered tour 2, 3, 6 would take 6.
TEST(CoverageBound, PriorityOrderCountsTheEmptyMovesBetweenFields) {
  const CoverageBound bound = coverageBound(mapFrom({"..22..1"}, 2));
  EXPECT_EQ(bound.task_cells, 3);
  EXPECT_EQ(bound.fields, 2);
  EXPECT_EQ(bound.order, CoverageBound::Order::Exact);
  EXPECT_EQ(bound.min_moves, 10);
  EXPECT_NEAR(bound.maxEfficiency(), 0.3, 1e-12);
}

// A wall makes the way round longer: the cell behind it at (0, 2) is 4 moves from the start
// ((1, 0), (2, 1), (1, 2), (0, 2), cutting corners), so 3 of them cover nothing; the cell at
// (0, 4) is walled off and is not part of what a route can cover.
TEST(CoverageBound, WallsLengthenTheWayAndWalledOffCellsDoNotCount) {
  const CoverageBound bound = coverageBound(mapFrom({".#1#1", ".#.##", "....."}, 1));
  EXPECT_EQ(bound.task_cells, 1);
  EXPECT_EQ(bound.min_moves, 4);
}

// Many fields: the spanning-tree bound is still below what a planner achieves. (Every planner's
// routes on the scenario maps are checked against the exact bound in the conformance suite.)
TEST(CoverageBound, ManyFieldsBoundStaysBelowTheTspRoute) {
  std::vector<std::string> rows(15, std::string(15, '.'));
  for (int r = 1; r < 15; r += 3) {
    for (int c = 1; c < 15; c += 3) rows[r][c] = ((r + c) % 2) ? '1' : '2';
  }
  const grid::TaskMap scattered = mapFrom(rows, 2);
  const CoverageBound many = coverageBound(scattered);
  EXPECT_EQ(many.order, CoverageBound::Order::SpanningTrees);
  EXPECT_EQ(many.fields, 25);
  EXPECT_GT(many.min_moves, many.task_cells);
  PlanningProblem problem;
  problem.map = &scattered;
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 1e6;  // no recharge: the bound then covers the whole route
  problem.settings = settings;
  const PlanResult tsp = makePlanner("tsp")->plan(problem, StopCondition());
  ASSERT_EQ(tsp.status, PlanStatus::Complete) << tsp.message;
  EXPECT_LE(many.min_moves, tsp.route.metrics.path_length);
}

// The checker: on small random maps the bound never exceeds the true fewest moves, found by a
// breadth-first search over (position, covered cells) under the environment's move and
// priority rules.
int fewestMovesByExhaustiveSearch(const grid::TaskMap& map) {
  std::vector<int> task;  // reachable task cells
  const std::vector<std::uint8_t> reachable = reachableFrom(map, map.start());
  for (int i = 0; i < map.cellCount(); ++i) {
    if (map.isTask(map.cellOf(i)) && reachable[i]) task.push_back(i);
  }
  const int all = (1 << task.size()) - 1;
  std::vector<int> moves(static_cast<std::size_t>(map.cellCount()) << task.size(), -1);
  const auto state = [&](int cell, int covered) { return (covered * map.cellCount()) + cell; };
  std::deque<std::pair<int, int>> queue{{map.index(map.start()), 0}};
  moves[state(map.index(map.start()), 0)] = 0;
  while (!queue.empty()) {
    const auto [cell, covered] = queue.front();
    queue.pop_front();
    if (covered == all) return moves[state(cell, covered)];
    int current_level = 99;
    for (std::size_t t = 0; t < task.size(); ++t) {
      if (!((covered >> t) & 1))
        current_level = std::min(current_level, map.level(map.cellOf(task[t])));
    }
    for (grid::Move m : grid::kAllMoves) {
      const grid::Cell next = grid::step(map.cellOf(cell), m);
      if (!map.isFlyable(next)) continue;
      int now = covered;
      for (std::size_t t = 0; t < task.size(); ++t) {
        if (task[t] == map.index(next) && map.level(next) == current_level) now |= 1 << t;
      }
      int& seen = moves[state(map.index(next), now)];
      if (seen >= 0) continue;
      seen = moves[state(cell, covered)] + 1;
      queue.push_back({map.index(next), now});
    }
  }
  return 0;  // no task cell reachable
}

TEST(CoverageBound, NeverAboveTheExhaustiveFewestMoves) {
  std::mt19937_64 rng(11);
  int tight = 0;
  const int maps = 300;
  for (int i = 0; i < maps; ++i) {
    std::vector<std::string> rows(2 + rng() % 3, std::string(3 + rng() % 3, '.'));
    int cells = 0;
    for (std::string& row : rows) {
      for (char& ch : row) {
        const int roll = static_cast<int>(rng() % 10);
        if (roll < 2) ch = '#';
        if (roll >= 7 && cells < 7) {
          ch = static_cast<char>('1' + rng() % 3);
          ++cells;
        }
      }
    }
    rows[0][0] = '.';  // the start
    const grid::TaskMap map = mapFrom(rows, 3);
    const CoverageBound bound = coverageBound(map);
    const int truth = fewestMovesByExhaustiveSearch(map);
    ASSERT_LE(bound.min_moves, truth) << ::testing::PrintToString(rows);
    tight += bound.min_moves == truth;
  }
  EXPECT_GT(tight, maps / 2);  // and it is a useful bound: exact on most small maps
}

// An elongated field: the bound treats a field as reachable from its nearest cell, so it misses
// the sweep back (true fewest moves 11: right along the 1s, back to the 2).
TEST(CoverageBound, ElongatedFieldsMakeItLooseButStillBelow) {
  std::vector<std::string> rows = {"2.11111"};
  grid::TaskMap map = mapFrom(rows, 2);
  map.setStart({0, 1});
  EXPECT_EQ(fewestMovesByExhaustiveSearch(map), 11);
  EXPECT_EQ(coverageBound(map).min_moves, 7);
}

}  // namespace
}  // namespace hcpp::planner
