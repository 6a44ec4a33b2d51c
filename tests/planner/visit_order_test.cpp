#include "../planner/paper_settings.h"
#include "planner/visit_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "grid/map_format.h"
#include "planner/grid_paths.h"
#include "planner/recharge_schedule.h"

namespace hcpp::planner {
namespace {

TEST(GridPaths, AStarMatchesTheDistanceField) {
  const grid::TaskMap map = grid::parseMap(
      "S...#....\n"
      ".##.#.##.\n"
      ".#..#..#.\n"
      ".#.###.#1\n"
      "...#.....\n",
      "maze.map");
  PathFinder paths(map);
  const std::vector<double> field = distanceField(map, {map.start()});
  for (int i = 0; i < map.cellCount(); ++i) {
    const grid::Cell c = map.cellOf(i);
    if (!map.isFlyable(c)) continue;
    if (field[i] == kUnreachable) {
      EXPECT_THROW(paths.shortestPath(map.start(), c), std::runtime_error);
      continue;
    }
    grid::Cell at = map.start();
    double length = 0;
    for (grid::Move m : paths.shortestPath(map.start(), c)) {
      at = grid::step(at, m);
      ASSERT_TRUE(map.isFlyable(at));
      length += grid::moveLength(m);
    }
    EXPECT_EQ(at, c);
    EXPECT_NEAR(length, field[i], 1e-9);
  }
  EXPECT_DOUBLE_EQ(octileDistance({0, 0}, {3, 1}), 2 + std::sqrt(2.0));
}

TEST(VisitOrder, ImprovementNeverLengthensAndKeepsEveryNode) {
  const grid::TaskMap map(40, 40);
  std::mt19937 rng(3);
  std::vector<grid::Cell> cells;
  for (int i = 0; i < 120; ++i) cells.push_back({int(rng() % 40), int(rng() % 40)});
  const CellDistances d(map, cells, false);
  std::vector<int> order(cells.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin() + 1, order.end(), rng);
  const double before = openPathLength(order, d);
  improveOpenPath(order, d, 10, 50, {});
  EXPECT_LT(openPathLength(order, d), 0.5 * before);
  EXPECT_EQ(order[0], 0);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], static_cast<int>(i));
}

TEST(VisitOrder, SolvesALineOptimally) {
  const grid::TaskMap map(1, 10);
  std::vector<grid::Cell> cells{{0, 0}};
  for (int c : {7, 2, 9, 4, 1, 8, 3, 6, 5}) cells.push_back({0, c});
  const CellDistances d(map, cells, true);
  std::vector<int> order = nearestNeighbourPath(d, 0);
  improveOpenPath(order, d, 9, 10, {});
  EXPECT_DOUBLE_EQ(openPathLength(order, d), 9);
}

// Exact distances cost a whole-map search per cell: the limit on cells holds, and on a large
// map a level far below it still gets octile distances (the 698 x 903 field of 1447 cells).
TEST(VisitOrder, ExactDistancesOnlyWhereTheirSearchesAreAffordable) {
  const grid::TaskMap paper(12, 12);
  EXPECT_TRUE(exactDistancesAffordable(paper, 60, 2500));
  EXPECT_FALSE(exactDistancesAffordable(paper, 61, 60));
  const grid::TaskMap field(189, 186);  // the sample field at 11 m
  EXPECT_TRUE(exactDistancesAffordable(field, 2500, 2500));
  const grid::TaskMap large(698, 903);
  EXPECT_FALSE(exactDistancesAffordable(large, 1447, 2500));
  EXPECT_TRUE(exactDistancesAffordable(large, 150, 2500));
  // A plan's lists share one allowance: two of 150 cells on the large map are one too many.
  ExactDistanceBudget budget(2500);
  EXPECT_TRUE(budget.spend(large, 150));
  EXPECT_FALSE(budget.spend(large, 150));
  EXPECT_TRUE(budget.spend(paper, 60));
}

}  // namespace
}  // namespace hcpp::planner

namespace hcpp::planner {
namespace {

TEST(RechargeSchedule, StopsWhereOneBatteryRunsOut) {
  // West pair and east pair do not fit in one battery of 7; the station is below the start.
  const grid::TaskMap map = grid::parseMap("11.S.11\n...C...\n", "r.map");
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 7;
  settings.energy.safety_margin = 0;
  settings.energy.k_load = 0;
  Environment env(map, settings, 1);
  PathFinder paths(map);
  const std::vector<grid::Cell> order{{0, 1}, {0, 0}, {0, 5}, {0, 6}};
  const std::vector<bool> stops = planRechargeStops(env, paths, order);
  EXPECT_EQ(stops, (std::vector<bool>{false, true, false, false}));
}

TEST(RechargeSchedule, NoStopsWhenEverythingFits) {
  const grid::TaskMap map = grid::parseMap("11.B.11\n", "r.map");
  Environment env(map, paperSettings(), 1);
  PathFinder paths(map);
  const std::vector<bool> stops = planRechargeStops(env, paths, {{0, 1}, {0, 0}, {0, 5}, {0, 6}});
  EXPECT_EQ(stops, std::vector<bool>(4, false));
}

}  // namespace
}  // namespace hcpp::planner
