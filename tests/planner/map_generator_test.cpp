#include "planner/map_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <queue>
#include <set>

#include "grid/errors.h"
#include "grid/map_format.h"
#include "grid/move.h"
#include "planner/coverage_bound.h"

namespace hcpp::planner {
namespace {

// 8-connected groups of same-level task cells.
int fieldCount(const grid::TaskMap& map) {
  std::vector<char> seen(static_cast<std::size_t>(map.cellCount()), 0);
  int fields = 0;
  for (int i = 0; i < map.cellCount(); ++i) {
    const grid::Cell c = map.cellOf(i);
    if (seen[i] || !map.isTask(c)) continue;
    ++fields;
    std::queue<grid::Cell> queue;
    queue.push(c);
    seen[i] = 1;
    while (!queue.empty()) {
      const grid::Cell at = queue.front();
      queue.pop();
      for (grid::Move m : grid::kAllMoves) {
        const grid::Cell n = grid::step(at, m);
        if (!map.inBounds(n) || seen[map.index(n)] || map.level(n) != map.level(c)) continue;
        seen[map.index(n)] = 1;
        queue.push(n);
      }
    }
  }
  return fields;
}

TEST(MapGenerator, SameSeedSameMapOtherSeedOtherMap) {
  const MapGeneratorOptions options;
  EXPECT_EQ(grid::formatMap(generatePaperLikeMap(options, 7)),
            grid::formatMap(generatePaperLikeMap(options, 7)));
  EXPECT_NE(grid::formatMap(generatePaperLikeMap(options, 7)),
            grid::formatMap(generatePaperLikeMap(options, 8)));
}

TEST(MapGenerator, MapsAreLikeThePapersAndFullyReachable) {
  const MapGeneratorOptions options;
  std::set<int> sizes, levels;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const grid::TaskMap map = generatePaperLikeMap(options, seed);
    EXPECT_GE(map.rows(), 10);
    EXPECT_LE(map.rows(), 16);
    EXPECT_GE(map.cols(), 10);
    EXPECT_LE(map.cols(), 16);
    EXPECT_GE(map.levels(), 2);
    EXPECT_LE(map.levels(), 3);
    const grid::ClassCounts counts = map.counts();
    for (int k = 0; k < map.levels(); ++k) EXPECT_GT(counts.per_level[k], 0) << "level " << k + 1;
    EXPECT_GE(map.taskCellCount(), 25);
    EXPECT_LE(map.taskCellCount(), 60);
    ASSERT_EQ(map.stations().size(), 1u);
    EXPECT_EQ(map.start(), map.stations().front());
    const grid::Cell s = map.start();
    EXPECT_TRUE((s.row == 0 || s.row == map.rows() - 1) && (s.col == 0 || s.col == map.cols() - 1));
    // Blobs, not speckle: a handful of fields, each of several cells on average.
    const int fields = fieldCount(map);
    EXPECT_LE(fields, map.levels() + 2 + 3);  // fields of one level may split or merge a little
    EXPECT_GE(map.taskCellCount() / fields, 4);
    // Everything reachable: the coverage bound counts every task cell.
    EXPECT_EQ(coverageBound(map).task_cells, map.taskCellCount());
    sizes.insert(map.rows());
    levels.insert(map.levels());
  }
  EXPECT_GE(sizes.size(), 5u);  // the range is used, not one size
  EXPECT_EQ(levels.size(), 2u);
}

TEST(MapGenerator, WiderOptionsForTrainingStreams) {
  MapGeneratorOptions options;
  options.min_size = 8;
  options.max_size = 24;
  options.min_stations = 0;
  options.max_stations = 2;
  options.random_start = true;
  options.max_task = 120;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const grid::TaskMap map = generatePaperLikeMap(options, seed);
    EXPECT_LE(map.stations().size(), 2u);
    EXPECT_FALSE(map.isTask(map.start()));
    EXPECT_EQ(coverageBound(map).task_cells, map.taskCellCount()) << seed;
  }
}

// Patches of a real field: task cells everywhere but the headland (one or two edge strips,
// where the station stands) and the obstacle walls; every level present, all reachable.
TEST(MapGenerator, SolidFieldPatches) {
  MapGeneratorOptions options;
  options.solid = true;
  options.min_size = 8;
  options.max_size = 24;
  EXPECT_EQ(grid::formatMap(generatePaperLikeMap(options, 3)),
            grid::formatMap(generatePaperLikeMap(options, 3)));
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const grid::TaskMap map = generatePaperLikeMap(options, seed);
    const grid::ClassCounts counts = map.counts();
    for (int k = 0; k < map.levels(); ++k) EXPECT_GT(counts.per_level[k], 0) << "level " << k + 1;
    // Free ground only on the edges: every non-task, non-obstacle cell lies within two cells of
    // the map's border.
    int free_cells = 0;
    for (int i = 0; i < map.cellCount(); ++i) {
      const grid::Cell c = map.cellOf(i);
      if (map.isTask(c) || map.isObstacle(c)) continue;
      ++free_cells;
      const int border = std::min({c.row, c.col, map.rows() - 1 - c.row, map.cols() - 1 - c.col});
      EXPECT_LE(border, 1) << c.row << "," << c.col;
    }
    EXPECT_GT(map.taskCellCount(), free_cells);
    ASSERT_EQ(map.stations().size(), 1u);
    EXPECT_FALSE(map.isTask(map.stations().front()));
    EXPECT_EQ(coverageBound(map).task_cells, map.taskCellCount());
  }
}

TEST(MapGenerator, InconsistentOptionsAreRefusedByName) {
  MapGeneratorOptions options;
  options.min_size = 12;
  options.max_size = 10;
  EXPECT_THROW(generatePaperLikeMap(options, 0), InputError);
  options = {};
  options.min_task = 90;  // cannot fit a 10 x 10 grid with room to fly
  options.max_task = 95;
  try {
    generatePaperLikeMap(options, 0);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("task cells"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hcpp::planner
