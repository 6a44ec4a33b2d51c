#include "../planner/paper_settings.h"
#include "planner/observation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::planner {
namespace {

float at(const Observation& o, const ObservationShape& s, int channel, int r, int c) {
  return o.grid[(channel * s.height + r) * s.width + c];
}

// 30 x 26 (not square, larger than the crops), two levels and obstacles scattered over it, the
// station and start in the bottom-left corner.
grid::TaskMap scatteredMap() {
  grid::TaskMap map(30, 26, 2);
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 26; ++c) {
      if ((r * 7 + c * 3) % 5 == 0) map.set({r, c}, grid::CellClass::priority(1 + (r + c) % 2));
      if ((r * 5 + c) % 17 == 0 && !map.isTask({r, c}))
        map.set({r, c}, grid::CellClass::obstacle());
    }
  }
  map.set({29, 0}, grid::CellClass::nonTask());
  map.addStation({29, 0});
  map.setStart({29, 0});
  return map;
}

// A few moves away from the corner, so the UAV is off the edge and some cells are covered.
void walkAFewSteps(Environment& env) {
  for (grid::Move m : {grid::Move::N, grid::Move::NE, grid::Move::NE, grid::Move::E}) {
    if (env.isValidMove(m)) env.step(m);
  }
}

TEST(Observation, FullMapChannelsAndScalars) {
  const grid::TaskMap map = grid::parseMap("B12\n.#1\n", "o.map");
  Environment env(map, paperSettings(), 1);
  ObservationSettings settings;
  settings.mode = "full";
  ObservationBuilder builder(map, settings);
  ASSERT_TRUE(builder.fullMap());
  const ObservationShape s = builder.shape();
  EXPECT_EQ(s.channels, 2 + 6);
  EXPECT_EQ(s.height, 2);
  EXPECT_EQ(s.width, 3);
  EXPECT_EQ(s.scalars, 4 + 4 + 5);
  env.step(grid::Move::E);  // covers (0, 1), level 1
  Observation o;
  builder.build(env, o);
  ASSERT_EQ(o.grid.size(), std::size_t(8 * 6));
  EXPECT_EQ(at(o, s, 0, 0, 1), 0.0f);  // covered: no longer in the level-1 plane
  EXPECT_EQ(at(o, s, 2, 0, 1), 1.0f);  // covered plane
  EXPECT_EQ(at(o, s, 0, 1, 2), 1.0f);  // level 1 still open
  EXPECT_EQ(at(o, s, 1, 0, 2), 1.0f);  // level 2
  EXPECT_EQ(at(o, s, 7, 1, 2), 1.0f);  // current-level plane
  EXPECT_EQ(at(o, s, 7, 0, 2), 0.0f);
  EXPECT_EQ(at(o, s, 4, 1, 1), 1.0f);  // obstacle
  EXPECT_EQ(at(o, s, 5, 0, 0), 1.0f);  // station
  EXPECT_EQ(at(o, s, 6, 0, 1), 1.0f);  // UAV
  EXPECT_FLOAT_EQ(std::accumulate(o.grid.begin() + 6 * 6, o.grid.begin() + 7 * 6, 0.0f), 1.0f);
  EXPECT_LT(o.scalars[0], 1.0f);        // battery used
  EXPECT_FLOAT_EQ(o.scalars[4], 0.5f);  // half of level 1 left
  EXPECT_FLOAT_EQ(o.scalars[5], 1.0f);  // all of level 2 left
  EXPECT_FLOAT_EQ(o.scalars[6], 1.0f);  // k* = 1
  EXPECT_FLOAT_EQ(o.scalars[7], 0.0f);
  EXPECT_FLOAT_EQ(o.scalars[8], 0.0f);         // UAV row 0 of 2
  EXPECT_FLOAT_EQ(o.scalars[9], 1.0f / 3.0f);  // column 1 of 3
  // The open level-1 cell (1, 2) lies one row down and one column right.
  EXPECT_FLOAT_EQ(o.scalars[10], 0.5f);
  EXPECT_FLOAT_EQ(o.scalars[11], 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(o.scalars[12], static_cast<float>(std::sqrt(2.0) / std::sqrt(13.0)));
}

TEST(Observation, LocalCropAndGlobalViewHaveFixedSizes) {
  ObservationSettings settings;
  settings.mode = "local_global";
  settings.local_size = 5;
  settings.global_size = 4;
  const grid::TaskMap small = grid::parseMap("S1.\n...\n", "s.map");
  grid::TaskMap big(40, 40, 1);
  big.set({10, 10}, grid::CellClass::priority(1));
  big.setStart({0, 0});
  for (const grid::TaskMap* map : {&small, static_cast<const grid::TaskMap*>(&big)}) {
    Environment env(*map, paperSettings(), 1);
    ObservationBuilder builder(*map, settings);
    EXPECT_EQ(builder.shape().height, 5);
    EXPECT_EQ(builder.shape().global_size, 4);
    Observation o;
    builder.build(env, o);
    EXPECT_EQ(o.grid.size(), std::size_t(7 * 5 * 5));
    EXPECT_EQ(o.global.size(), std::size_t(7 * 4 * 4));
    // The UAV is in the centre; at the map corner, the cells beyond read as obstacles.
    EXPECT_EQ(o.grid[(5 * 5 + 2) * 5 + 2], 1.0f);
    EXPECT_EQ(o.grid[(3 * 5 + 0) * 5 + 0], 1.0f);
  }
  // In the 40x40 map's global view, the one task cell is 1/100 of its block.
  Environment env(big, paperSettings(), 1);
  ObservationBuilder builder(big, settings);
  Observation o;
  builder.build(env, o);
  EXPECT_FLOAT_EQ(o.global[(0 * 4 + 1) * 4 + 1], 0.01f);
}

// The crop and the pooled view, read straight from the state, agree with cropping and pooling
// the full-map planes.
TEST(Observation, CropAndPooledViewMatchTheFullPlanes) {
  const grid::TaskMap map = scatteredMap();
  Environment env(map, paperSettings(), 1);
  walkAFewSteps(env);
  ObservationSettings full_settings;
  full_settings.mode = "full";
  ObservationSettings split_settings;
  split_settings.mode = "local_global";
  split_settings.local_size = 7;
  split_settings.global_size = 5;
  const ObservationBuilder full(map, full_settings), split(map, split_settings);
  Observation f, o;
  full.build(env, f);
  split.build(env, o);
  const int channels = full.shape().channels;
  const grid::Cell at = env.position();
  for (int ch = 0; ch < channels; ++ch) {
    for (int dr = 0; dr < 7; ++dr) {
      for (int dc = 0; dc < 7; ++dc) {
        const grid::Cell c{at.row - 3 + dr, at.col - 3 + dc};
        const float expected = map.inBounds(c) ? f.grid[(ch * 30 + c.row) * 26 + c.col]
                                               : (ch == map.levels() + 2 ? 1.0f : 0.0f);
        EXPECT_EQ(o.grid[(ch * 7 + dr) * 7 + dc], expected) << ch << " " << dr << " " << dc;
      }
    }
    for (int gr = 0; gr < 5; ++gr) {
      for (int gc = 0; gc < 5; ++gc) {
        double sum = 0;
        int cells = 0;
        for (int r = gr * 30 / 5; r < (gr + 1) * 30 / 5; ++r) {
          for (int c = gc * 26 / 5; c < (gc + 1) * 26 / 5; ++c) {
            sum += f.grid[(ch * 30 + r) * 26 + c];
            ++cells;
          }
        }
        EXPECT_NEAR(o.global[(ch * 5 + gr) * 5 + gc], sum / cells, 1e-6) << ch << " " << gr << gc;
      }
    }
  }
}

TEST(Observation, SmallMapsGetALocalCropAndTheWholeMapCellForCell) {
  const grid::TaskMap map = scatteredMap();
  Environment env(map, paperSettings(), 1);
  walkAFewSteps(env);
  ObservationSettings full_settings;
  full_settings.mode = "full";
  const ObservationSettings defaults;  // auto: 30 <= full_map_max, so local_full
  const ObservationBuilder full(map, full_settings), small(map, defaults);
  EXPECT_EQ(small.shape().height, defaults.small_local_size);
  EXPECT_EQ(small.shape().global_size, 30);
  Observation f, o;
  full.build(env, f);
  small.build(env, o);
  for (int ch = 0; ch < full.shape().channels; ++ch) {
    for (int r = 0; r < 30; ++r) {
      for (int c = 0; c < 26; ++c) {
        int block_col = 0;
        while ((block_col + 1) * 26 / 30 <= c) ++block_col;
        EXPECT_EQ(o.global[(ch * 30 + r) * 30 + block_col], f.grid[(ch * 30 + r) * 26 + c])
            << ch << " " << r << " " << c;
      }
    }
  }
}

ObservationSettings generalSettings() {
  ObservationSettings settings;
  settings.mode = "general";
  settings.local_size = 5;
  settings.global_size = 3;
  settings.global_block = 3;
  return settings;
}

// One network serves every map: the same shape whatever the map's size and number of levels.
TEST(Observation, GeneralModeHasOneShapeForEveryMap) {
  const grid::TaskMap small = grid::parseMap("S1.\n...\n", "s.map");
  const grid::TaskMap three_levels = grid::parseMap("S123\n....\n3.21\n", "t.map");
  const grid::TaskMap big = scatteredMap();
  const ObservationShape first = ObservationBuilder(small, generalSettings()).shape();
  EXPECT_EQ(first.channels, kGeneralChannels);
  EXPECT_EQ(first.scalars, kGeneralScalars);
  EXPECT_EQ(first.height, 5);
  EXPECT_EQ(first.global_size, 3);
  for (const grid::TaskMap* map : {&three_levels, &big}) {
    const ObservationBuilder builder(*map, generalSettings());
    EXPECT_TRUE(builder.shape() == first) << builder.shape().describe();
    Environment env(*map, paperSettings(), 1);
    Observation o;
    builder.build(env, o);
    EXPECT_EQ(o.grid.size(), std::size_t(kGeneralChannels * 25));
    EXPECT_EQ(o.global.size(), std::size_t(kGeneralChannels * 9));
    EXPECT_EQ(o.scalars.size(), std::size_t(kGeneralScalars));
  }
}

// Channels relative to the current level: k*'s cells, later levels' cells, covered; the
// egocentric global view pools blocks around the UAV; the way to the next cell is a unit vector.
TEST(Observation, GeneralModeChannelsFollowTheCurrentLevel) {
  // Row 0: station/start, level 1, level 2, level 3; the UAV flies east over level 1.
  const grid::TaskMap map = grid::parseMap("S123\n....\n....\n", "g.map");
  Environment env(map, paperSettings(), 1);
  const ObservationBuilder builder(map, generalSettings());
  const ObservationShape s = builder.shape();
  Observation o;
  builder.build(env, o);
  // The crop is centred on the UAV at (0, 0): crop cell (2, 3) is map cell (0, 1).
  EXPECT_EQ(at(o, s, 0, 2, 3), 1.0f);   // level 1 = k*: the current level's plane
  EXPECT_EQ(at(o, s, 1, 2, 4), 1.0f);   // level 2: a later level
  EXPECT_EQ(at(o, s, 4, 0, 0), 1.0f);   // off the map reads as an obstacle
  EXPECT_EQ(at(o, s, 5, 2, 2), 1.0f);   // station under the UAV
  EXPECT_EQ(at(o, s, 6, 2, 2), 1.0f);   // UAV in the centre
  EXPECT_FLOAT_EQ(o.scalars[4], 1.0f);  // all of k* left
  EXPECT_FLOAT_EQ(o.scalars[5], 1.0f);  // all task cells left
  EXPECT_FLOAT_EQ(o.scalars[6], 0.0f);  // level 1 of 3 is not the last
  EXPECT_FLOAT_EQ(o.scalars[7], 0.0f);  // next cell straight east: unit vector (0, 1)
  EXPECT_FLOAT_EQ(o.scalars[8], 1.0f);
  EXPECT_FLOAT_EQ(o.scalars[9], 1.0f / 9.0f);  // one cell of the 9-cell-wide view
  // The centre block (offsets -1..1) holds the UAV's 3 x 3: 4 off-map cells of 9, the station
  // and the level-1 cell (0, 1).
  const int blocks = 9;
  const int centre = 4;
  EXPECT_FLOAT_EQ(o.global[4 * blocks + centre], 5.0f / 9.0f);
  EXPECT_FLOAT_EQ(o.global[0 * blocks + centre], 1.0f / 9.0f);
  EXPECT_FLOAT_EQ(o.global[5 * blocks + centre], 1.0f / 9.0f);

  env.step(grid::Move::E);  // covers level 1: level 2 becomes k*
  builder.build(env, o);
  EXPECT_EQ(at(o, s, 2, 2, 2), 1.0f);  // the covered cell under the UAV
  EXPECT_EQ(at(o, s, 0, 2, 3), 1.0f);  // level 2 is now the current level's plane
  EXPECT_EQ(at(o, s, 1, 2, 4), 1.0f);  // level 3 the later one
  EXPECT_FLOAT_EQ(o.scalars[5], 2.0f / 3.0f);

  ObservationSettings even = generalSettings();
  even.global_block = 4;
  EXPECT_THROW(ObservationBuilder(map, even), InputError);
}

// Hierarchical planning's focus: k* cells outside the window read as non-task ground, and
// the share left and the way to the next cell are the window's.
TEST(Observation, GeneralModeFocusNarrowsTheCurrentLevelToAWindow) {
  const grid::TaskMap map = grid::parseMap("S1.1\n....\n...1\n", "f.map");
  Environment env(map, paperSettings(), 1);
  const ObservationBuilder builder(map, generalSettings());
  const ObservationShape s = builder.shape();
  std::vector<std::uint8_t> cells(map.cellCount(), 0);
  cells[map.index({2, 3})] = 1;  // the window: the far level-1 cell only
  ObservationFocus focus;
  focus.cells = &cells;
  focus.remaining = 1;
  focus.total = 2;
  focus.target = map.index({2, 3});
  focus.target_distance = 3.5;  // the builder only scales what it is given
  Observation o;
  builder.build(env, o, &focus);
  EXPECT_EQ(at(o, s, 0, 2, 3), 0.0f);  // (0, 1): level 1, outside the window
  EXPECT_EQ(at(o, s, 1, 2, 3), 0.0f);  // ... not as a later level's cell
  EXPECT_EQ(at(o, s, 3, 2, 3), 1.0f);  // ... but as ground with nothing to do
  EXPECT_FLOAT_EQ(o.scalars[4], 0.5f);
  EXPECT_FLOAT_EQ(o.scalars[7], static_cast<float>(2 / std::sqrt(13.0)));  // towards (2, 3)
  EXPECT_FLOAT_EQ(o.scalars[8], static_cast<float>(3 / std::sqrt(13.0)));
  EXPECT_FLOAT_EQ(o.scalars[9], static_cast<float>(focus.target_distance / 9.0));
  builder.build(env, o);  // without the focus, the near cell is k*'s again
  EXPECT_EQ(at(o, s, 0, 2, 3), 1.0f);

  ObservationSettings per_level;
  const ObservationBuilder other(map, per_level);
  EXPECT_THROW(other.build(env, o, &focus), InputError);
}

TEST(Observation, EvenLocalSizeIsRefused) {
  ObservationSettings settings;
  settings.local_size = 6;
  const grid::TaskMap map = grid::parseMap("S1\n", "s.map");
  EXPECT_THROW(ObservationBuilder(map, settings), InputError);
  settings.local_size = 7;
  settings.small_local_size = 4;
  EXPECT_THROW(ObservationBuilder(map, settings), InputError);
}

}  // namespace
}  // namespace hcpp::planner
