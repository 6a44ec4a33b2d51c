#include "geo/straight_transits.h"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "grid/map_format.h"
#include "route_test_util.h"

namespace hcpp::geo {
namespace {

using grid::Cell;

// Cell (2, 2) is the only obstacle.
const char* kOneObstacle =
    "cell_size 10\n"
    "S...1\n"
    ".....\n"
    "..#..\n"
    ".....\n"
    ".....\n";

// The same question answered cell by cell with the exact segment-square test.
bool clearByBruteForce(const grid::TaskMap& map, GridPoint a, GridPoint b) {
  for (int r = -1; r <= map.rows(); ++r) {
    for (int c = -1; c <= map.cols(); ++c) {
      if (map.isFlyable({r, c})) continue;
      if (testing::segmentMeetsCell(a.row, a.col, b.row, b.col, {r, c})) return false;
    }
  }
  return true;
}

TEST(StraightTransits, ALineIsBlockedByAnObstacleItCrossesGrazesOrRunsAlong) {
  const grid::TaskMap map = grid::parseMap(kOneObstacle, "one.map");
  EXPECT_FALSE(segmentIsClear(map, {0, 0}, {4, 4}));      // through its centre
  EXPECT_FALSE(segmentIsClear(map, {0, 3}, {3, 0}));      // through its corner (1.5, 1.5) only
  EXPECT_FALSE(segmentIsClear(map, {0, 2.5}, {4, 2.5}));  // along its east side
  EXPECT_FALSE(segmentIsClear(map, {2, 0}, {2, 1.5}));    // ends on its west side
  EXPECT_FALSE(segmentIsClear(map, {0, 0}, {0, 5}));      // leaves the map
  EXPECT_TRUE(segmentIsClear(map, {0, 2.6}, {4, 2.6}));   // beside it
  EXPECT_TRUE(segmentIsClear(map, {0, 0}, {1, 4}));       // above it
  EXPECT_TRUE(segmentIsClear(map, {4, 0}, {4, 4}));       // a row below it
  EXPECT_TRUE(segmentIsClear(map, {3, 3}, {3, 3}));       // a point
}

// A map with obstacles scattered at random over `share` of it, the start and one task cell in
// the top-left corner.
grid::TaskMap randomObstacles(int rows, int cols, double share, std::mt19937& rng) {
  std::string text = "cell_size 10\n";
  std::bernoulli_distribution obstacle(share);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) text += r == 0 && c < 2 ? "S1"[c] : obstacle(rng) ? '#' : '.';
    text += '\n';
  }
  return grid::parseMap(text, "random.map");
}

TEST(StraightTransits, AgreesWithTheExactTestOnRandomSegments) {
  std::mt19937 rng(7);
  const int rows = 12, cols = 15;
  const grid::TaskMap map = randomObstacles(rows, cols, 0.12, rng);
  // Leg vertices lie on multiples of half a cell (centres, edge middles and corners); a few
  // points just outside the map test the edge.
  std::uniform_int_distribution<int> half_row(-1, 2 * rows - 1), half_col(-1, 2 * cols - 1);
  int clear = 0, blocked = 0;
  for (int i = 0; i < 4000; ++i) {
    const GridPoint a{half_row(rng) / 2.0, half_col(rng) / 2.0};
    const GridPoint b{half_row(rng) / 2.0, half_col(rng) / 2.0};
    const bool expected = clearByBruteForce(map, a, b);
    ASSERT_EQ(segmentIsClear(map, a, b), expected)
        << "(" << a.row << ", " << a.col << ") - (" << b.row << ", " << b.col << ")";
    (expected ? clear : blocked) += 1;
  }
  // Both answers are exercised.
  EXPECT_GT(clear, 200);
  EXPECT_GT(blocked, 200);
}

double polylineLength(const std::vector<GridPoint>& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    length += std::hypot(path[i].row - path[i - 1].row, path[i].col - path[i - 1].col);
  }
  return length;
}

TEST(StraightTransits, StraightenedWalksKeepTheirEndsStayClearAndGetNoLonger) {
  std::mt19937 rng(11);
  const grid::TaskMap map = randomObstacles(20, 20, 0.15, rng);
  std::uniform_int_distribution<int> direction(0, 7);
  const int kDr[8] = {-1, -1, 0, 1, 1, 1, 0, -1}, kDc[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  int shortened = 0;
  for (int walk = 0; walk < 200; ++walk) {
    // A random walk of king moves over flyable cells, as a route's transit is.
    Cell at{0, 0};
    std::vector<GridPoint> path = {centreOf(at)};
    for (int step = 0; step < 40; ++step) {
      const int d = direction(rng);
      const Cell next{at.row + kDr[d], at.col + kDc[d]};
      if (!map.isFlyable(next)) continue;
      at = next;
      path.push_back(centreOf(at));
    }
    const std::vector<GridPoint> straight = straightenTransit(map, path);
    ASSERT_GE(straight.size(), std::min<std::size_t>(path.size(), 2));
    EXPECT_EQ(straight.front(), path.front());
    EXPECT_EQ(straight.back(), path.back());
    EXPECT_LE(polylineLength(straight), polylineLength(path) + 1e-9);
    // Every kept point is one of the walk's, in the walk's order.
    std::size_t from = 0;
    for (GridPoint p : straight) {
      while (from < path.size() && path[from] != p) ++from;
      ASSERT_LT(from, path.size()) << "a point that is not on the walk, or out of order";
    }
    // New segments are clear; a kept segment of the walk itself is one move (which may pass an
    // obstacle's corner diagonally, as a route may).
    for (std::size_t i = 1; i < straight.size(); ++i) {
      const GridPoint a = straight[i - 1], b = straight[i];
      const bool one_move = std::abs(a.row - b.row) <= 1 && std::abs(a.col - b.col) <= 1;
      EXPECT_TRUE(one_move || clearByBruteForce(map, a, b));
    }
    if (straight.size() < path.size()) shortened += 1;
  }
  EXPECT_GT(shortened, 100);
}

TEST(StraightTransits, FlownTurnsCountAHeadlandUTurnOnce) {
  // Two passes joined by a U-turn one cell wide, with spray switches on cell edges on the way.
  EXPECT_EQ(flownTurns({{0, 0}, {0, 1.5}, {0, 4}, {1, 4}, {1, 2.5}, {1, 0}}).manoeuvres, 1);
  // The same with a diagonal: east, south-west, west (135 + 45 degrees).
  EXPECT_EQ(flownTurns({{0, 0}, {0, 4}, {1, 3}, {1, 0}}).manoeuvres, 1);
  // A wider U-turn (two cells across) is two turns, and so is a staircase (alternate sides).
  EXPECT_EQ(flownTurns({{0, 0}, {0, 4}, {2, 4}, {2, 0}}).manoeuvres, 2);
  EXPECT_EQ(flownTurns({{0, 0}, {0, 1}, {1, 1}, {1, 2}, {2, 2}}).manoeuvres, 3);
  // Three quarter-turns on one side: the first two make the U-turn, the third is its own.
  EXPECT_EQ(flownTurns({{0, 0}, {0, 3}, {1, 3}, {1, 2}, {0, 2}}).manoeuvres, 2);
  // Turning back on the spot is one turn; a straight line, a point or nothing is none.
  EXPECT_EQ(flownTurns({{0, 0}, {0, 3}, {0, 1}}).manoeuvres, 1);
  EXPECT_EQ(flownTurns({{0, 0}, {0.5, 0.5}, {3, 3}, {3, 3}}).manoeuvres, 0);
  EXPECT_EQ(flownTurns({{2, 2}}).manoeuvres, 0);
  EXPECT_EQ(flownTurns({}).manoeuvres, 0);
  // A straight transit's slight bend is a turn too.
  EXPECT_EQ(flownTurns({{0, 0}, {0, 10}, {1, 20}}).manoeuvres, 1);
  EXPECT_NEAR(flownTurns({{0, 0}, {0, 10}, {1, 20}}).degrees, 5.7106, 1e-3);
  EXPECT_DOUBLE_EQ(flownTurns({{0, 0}, {0, 4}, {1, 3}, {1, 0}}).degrees, 180);
}

TEST(StraightTransits, FlownTurnsIgnoreTheRoundingOfASwitchWhereADiagonalCrossesTheBoundary) {
  // From the parcel's one-sortie mission: a pass north up column 35, a headland U-turn by a
  // diagonal, and the pass south down column 36. The sprayer opens where the diagonal crosses
  // the field boundary, an intersection a hundredth of a cell from the corner whose rounding
  // (1e-10 cells) bent that short stretch by 1e-8 radians: it was counted as two more turns.
  const std::vector<GridPoint> exact = {{26, 34},     {26, 35}, {15, 35},
                                        {15.5, 35.5}, {16, 36}, {22.5, 36}};
  std::vector<GridPoint> clipped = exact;
  clipped.insert(clipped.begin() + 3, GridPoint{15.012888543816, 35.012888543731});
  EXPECT_EQ(flownTurns(exact).manoeuvres, 2);  // the turn north, the U-turn
  EXPECT_EQ(flownTurns(clipped).manoeuvres, 2);
  EXPECT_NEAR(flownTurns(clipped).degrees, 270, 1e-6);
  // A real bend of a thousandth of a cell is still a turn.
  EXPECT_EQ(flownTurns({{0, 0}, {0, 5}, {0.001, 10}}).manoeuvres, 1);
}

TEST(StraightTransits, TheFlownTransitIsTheOneThatTurnsLeastWhereItJoinsThePasses) {
  const grid::TaskMap map = grid::parseMap("cell_size 10\nS..1\n....\n....\n....\n", "open.map");
  // A headland U-turn over a cell off the field: the pass east along row 1 switches off on the
  // edge (1, 2.5), turns at (1, 3) and switches on at the corner (1.5, 2.5) on the way to the
  // next pass west along row 2. Cut straight, the U-turn becomes three bends: kept as it is.
  const std::vector<GridPoint> u_turn = {{1, 2.5}, {1, 3}, {1.5, 2.5}};
  EXPECT_EQ(flyableTransit(map, u_turn, {{1, 0}}, {{2, 2}, {2, 0}}), u_turn);
  EXPECT_EQ(flownTurns({{1, 0}, {1, 2.5}, {1, 3}, {1.5, 2.5}, {2, 2}, {2, 0}}).manoeuvres, 1);
  EXPECT_EQ(flownTurns({{1, 0}, {1, 2.5}, {1.5, 2.5}, {2, 2}, {2, 0}}).manoeuvres, 2);
  // A staircase to a landing flies straight.
  const std::vector<GridPoint> stairs = {{0, 0}, {0, 1}, {1, 1}, {1, 2}, {2, 2}, {3, 3}};
  EXPECT_EQ(flyableTransit(map, stairs, {}, {}), (std::vector<GridPoint>{{0, 0}, {3, 3}}));
  // Between a pass east along row 0 and one west along row 3: fewer points, no more turns.
  const std::vector<GridPoint> hop = {{0, 2.5}, {0, 3}, {1, 3}, {2, 3}, {3, 2}, {3, 1.5}};
  const std::vector<GridPoint> flown = flyableTransit(map, hop, {{0, 0}}, {{3, 0}});
  const auto inContext = [](std::vector<GridPoint> stretch) {
    stretch.insert(stretch.begin(), GridPoint{0, 0});
    stretch.push_back({3, 0});
    return flownTurns(stretch).manoeuvres;
  };
  EXPECT_LE(inContext(flown), inContext(hop));
  EXPECT_LT(flown.size(), hop.size());
  EXPECT_EQ(flown.front(), hop.front());
  EXPECT_EQ(flown.back(), hop.back());
}

TEST(StraightTransits, ASwitchMovesRoundItsCellWhereThePassCanRunOnInstead) {
  const grid::TaskMap map = grid::parseMap(
      "cell_size 10\nS...........\n111......1..\n.........1..\n"
      ".........1..\n",
      "open.map");
  // A pass east along row 1 leaves its last cell (1, 2) by the corner (0.5, 2.5), flies row 0 with
  // the sprayer off and enters (1, 9) by the corner (0.5, 8.5) for a pass south: a lane change
  // of three turns round the cells (1, 3) to (1, 8), which the route may not cross (sprayed
  // earlier, say). Flying on along row 1 and switching on the edges the passes point at, it is
  // one turn, and shorter.
  const std::vector<GridPoint> before = {{1, 0}, {1, 2}, {0.5, 2.5}};
  const std::vector<GridPoint> stretch = {{0.5, 2.5}, {0, 3}, {0, 8}, {0.5, 8.5}};
  const std::vector<GridPoint> after = {{0.5, 8.5}, {1, 9}, {3, 9}};
  const auto anywhere = [](GridPoint, Cell) { return true; };
  const JoinedTransit joined =
      flyableJoin(map, stretch, {before, Cell{1, 2}}, {after, Cell{1, 9}}, anywhere);
  EXPECT_EQ(joined.stretch, (std::vector<GridPoint>{{1, 2.5}, {1, 8.5}}));
  EXPECT_EQ(joined.before.back(), joined.stretch.front());
  EXPECT_EQ(joined.after.front(), joined.stretch.back());
  EXPECT_EQ(joined.before.front(), before.front());
  EXPECT_EQ(joined.after.back(), after.back());
  const auto flight = [](const JoinedTransit& j) {
    std::vector<GridPoint> all = j.before;
    all.insert(all.end(), j.stretch.begin() + 1, j.stretch.end());
    all.insert(all.end(), j.after.begin() + 1, j.after.end());
    return all;
  };
  const JoinedTransit route{before, stretch, after};
  EXPECT_EQ(flownTurns(flight(route)).manoeuvres, 3);
  EXPECT_EQ(flownTurns(flight(joined)).manoeuvres, 1);
  const auto length = [](const std::vector<GridPoint>& path) {
    double sum = 0;
    for (std::size_t i = 1; i < path.size(); ++i) {
      sum += std::hypot(path[i].row - path[i - 1].row, path[i].col - path[i - 1].col);
    }
    return sum;
  };
  EXPECT_LT(length(flight(joined)), length(flight(route)));
  // The cells' centres stay on the flight: each is still sprayed.
  const std::vector<GridPoint> flown = flight(joined);
  for (GridPoint centre : {GridPoint{1, 2}, GridPoint{1, 9}}) {
    bool passed = false;
    for (std::size_t i = 1; i < flown.size(); ++i) {
      const GridPoint a = flown[i - 1], b = flown[i];
      const double cross =
          (b.row - a.row) * (centre.col - a.col) - (b.col - a.col) * (centre.row - a.row);
      passed =
          passed || (std::abs(cross) < 1e-9 && std::min(a.col, b.col) <= centre.col &&
                     centre.col <= std::max(a.col, b.col) && std::min(a.row, b.row) <= centre.row &&
                     centre.row <= std::max(a.row, b.row));
    }
    EXPECT_TRUE(passed) << centre.row << "," << centre.col;
  }

  // Switches that may not move, or a cell not given, keep the route's switches: the best of
  // flyableTransit's ways between them.
  const auto nowhere = [](GridPoint, Cell) { return false; };
  for (const JoinedTransit& fixed :
       {flyableJoin(map, stretch, {before, Cell{1, 2}}, {after, Cell{1, 9}}, nowhere),
        flyableJoin(map, stretch, {before, std::nullopt}, {after, std::nullopt}, anywhere)}) {
    EXPECT_EQ(fixed.before, before);
    EXPECT_EQ(fixed.after, after);
    EXPECT_EQ(fixed.stretch, flyableTransit(map, stretch, {{1, 0}, {1, 2}}, {{1, 9}, {3, 9}}));
  }
  // An obstacle on row 1 between the passes keeps the flight off it.
  const grid::TaskMap walled = grid::parseMap(
      "cell_size 10\nS...........\n111..#...1..\n.........1..\n"
      ".........1..\n",
      "walled.map");
  const JoinedTransit round =
      flyableJoin(walled, stretch, {before, Cell{1, 2}}, {after, Cell{1, 9}}, anywhere);
  for (std::size_t i = 1; i < round.stretch.size(); ++i) {
    EXPECT_TRUE(segmentIsClear(walled, round.stretch[i - 1], round.stretch[i])) << i;
  }
}

}  // namespace
}  // namespace hcpp::geo
