#include "grid/task_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::grid {
namespace {

TEST(Move, EightDistinctNeighboursWithTheirLengths) {
  std::set<Cell> seen;
  const Cell centre{5, 5};
  for (Move m : kAllMoves) {
    const Cell next = step(centre, m);
    EXPECT_LE(std::abs(next.row - 5), 1);
    EXPECT_LE(std::abs(next.col - 5), 1);
    EXPECT_NE(next, centre);
    seen.insert(next);
    EXPECT_DOUBLE_EQ(moveLength(m), isDiagonal(m) ? std::sqrt(2.0) : 1.0);
    EXPECT_EQ(parseMove(moveName(m)), m);
    EXPECT_EQ(moveBetween(centre, next), m);
  }
  EXPECT_EQ(seen.size(), 8u);
  EXPECT_EQ(step(centre, Move::N), (Cell{4, 5}));  // row 0 is the top
  EXPECT_EQ(step(centre, Move::NE), (Cell{4, 6}));
  EXPECT_EQ(step(centre, Move::SW), (Cell{6, 4}));
  EXPECT_FALSE(moveBetween(centre, {7, 5}).has_value());
  EXPECT_FALSE(parseMove("up").has_value());
}

TEST(TaskMap, BoundsAndFlyability) {
  const TaskMap map = parseMap("S1#\n.2.\n", "t.map");
  EXPECT_TRUE(map.inBounds({1, 2}));
  EXPECT_FALSE(map.inBounds({2, 0}));
  EXPECT_FALSE(map.inBounds({0, -1}));
  EXPECT_FALSE(map.isFlyable({0, 2}));
  EXPECT_TRUE(map.isFlyable({0, 1}));
  EXPECT_FALSE(map.canMove({0, 0}, Move::N));
  EXPECT_FALSE(map.canMove({0, 1}, Move::E));  // obstacle
  EXPECT_TRUE(map.canMove({0, 0}, Move::SE));
}

TEST(TaskMap, CountsAndHectares) {
  TaskMap map = parseMap("cell_size 20\nS11\n222\n#..\n", "t.map");
  const ClassCounts counts = map.counts();
  EXPECT_EQ(counts.per_level, (std::vector<int>{2, 3}));
  EXPECT_EQ(counts.task(), 5);
  EXPECT_EQ(map.taskCellCount(), 5);
  EXPECT_EQ(counts.non_task, 3);
  EXPECT_EQ(counts.obstacle, 1);
  EXPECT_DOUBLE_EQ(map.cellAreaM2(), 400.0);
  EXPECT_DOUBLE_EQ(map.hectares(counts.per_level[1]), 0.12);
}

TEST(TaskMap, StationsAndStartStayNonTask) {
  TaskMap map(2, 2, 2);
  map.set({0, 1}, CellClass::priority(1));
  EXPECT_THROW(map.addStation({0, 1}), std::invalid_argument);
  EXPECT_THROW(map.setStart({0, 1}), std::invalid_argument);
  EXPECT_THROW(map.addStation({2, 0}), std::invalid_argument);
  map.addStation({1, 1});
  EXPECT_THROW(map.addStation({1, 1}), std::invalid_argument);
  EXPECT_THROW(map.set({1, 1}, CellClass::obstacle()), std::invalid_argument);
  EXPECT_TRUE(map.isStation({1, 1}));
  EXPECT_THROW(map.set({1, 0}, CellClass::priority(3)), std::invalid_argument);
  EXPECT_THROW(CellClass::priority(6), std::invalid_argument);
  EXPECT_THROW(map.setLevels(0), std::invalid_argument);
  EXPECT_NO_THROW(map.validate("m"));
}

TEST(TaskMap, ValidateRejectsAMapWithNothingToPlan) {
  TaskMap map(2, 2);
  EXPECT_THROW(map.validate("m"), InputError);
}

TEST(TaskMap, LevelsCannotDropBelowAUsedLevel) {
  TaskMap map(1, 3, 3);
  map.set({0, 2}, CellClass::priority(3));
  EXPECT_THROW(map.setLevels(2), std::invalid_argument);
  map.set({0, 2}, CellClass::priority(2));
  map.setLevels(2);
  EXPECT_EQ(map.levels(), 2);
}

TEST(GeoRef, CellCentreAndCellAtAreInverse) {
  GeoRef geo;
  geo.origin_x = 1000.0;
  geo.origin_y = 2000.0;
  geo.cell_size = 20.0;
  for (Cell c : {Cell{0, 0}, Cell{3, 7}, Cell{12, 1}}) EXPECT_EQ(geo.cellAt(geo.cellCenter(c)), c);
  EXPECT_EQ(geo.cellAt({999.0, 2001.0}), (Cell{-1, -1}));
  double gt[6];
  geo.toGeoTransform(gt);
  EXPECT_DOUBLE_EQ(gt[5], -20.0);
}

}  // namespace
}  // namespace hcpp::grid
