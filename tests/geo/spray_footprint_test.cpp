// What the missions' boom puts on the ground, on hand-made lines whose footprint is known.
#include "geo/spray_footprint.h"

#include <gtest/gtest.h>

#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::geo {
namespace {

// Cells of 10 m: row 0 (and row 1 when asked) has task cells in columns 1 to 4.
grid::TaskMap strip(bool two_rows) {
  return grid::parseMap(std::string("cell_size 10\nS1111\n") + (two_rows ? ".1111\n" : ""),
                        "strip.map");
}

TEST(SprayFootprint, APassFromEdgeToEdgeSpraysItsCellsOnce) {
  const grid::TaskMap map = strip(false);
  // From the west edge of column 1 to the east edge of column 4, along row 0.
  const std::optional<SprayFootprint> once = sprayFootprint(map, {{{0, 0.5}, {0, 4.5}}}, 1.0);
  ASSERT_TRUE(once);
  EXPECT_NEAR(once->target_ha, 0.04, 1e-12);
  EXPECT_EQ(once->unsprayed_share, 0);
  EXPECT_EQ(once->twice_share, 0);
  EXPECT_EQ(once->outside_ha, 0);
  EXPECT_EQ(once->samples_per_cell, 10);
  EXPECT_FALSE(once->cut_to_boundary);

  const std::optional<SprayFootprint> twice =
      sprayFootprint(map, {{{0, 0.5}, {0, 4.5}}, {{0, 4.5}, {0, 0.5}}}, 1.0);
  EXPECT_EQ(twice->twice_share, 1);
  // Half the pass: half the strip dry; none when the route leaves the other half out.
  EXPECT_DOUBLE_EQ(sprayFootprint(map, {{{0, 0.5}, {0, 2.5}}}, 1.0)->unsprayed_share, 0.5);
  const std::optional<SprayFootprint> half =
      sprayFootprint(map, {{{0, 0.5}, {0, 2.5}}}, 1.0, {{0, 3}, {0, 4}});
  EXPECT_EQ(half->unsprayed_share, 0);
  EXPECT_NEAR(half->target_ha, 0.02, 1e-12);
  // A boom twice as wide sprays half of the (non-task) row beside it, inside the map.
  const grid::TaskMap beside = grid::parseMap("cell_size 10\nS1111\n.....\n", "beside.map");
  EXPECT_NEAR(sprayFootprint(beside, {{{0, 0.5}, {0, 4.5}}}, 2.0)->outside_ha, 0.02, 1e-12);
}

// A headland U-turn flown through the end cells' centres: each end cell has a quarter sprayed
// twice (the pass and the sideways move), and the outer corner only where the pivoting boom
// sweeps it (a quarter disc of radius half a cell, pi/16 of the cell), the rest dry.
TEST(SprayFootprint, AHeadlandUTurnSpraysAQuarterOfEachEndCellTwice) {
  const grid::TaskMap map = strip(true);
  const std::optional<SprayFootprint> f =
      sprayFootprint(map, {{{0, 0.5}, {0, 4}, {1, 4}, {1, 0.5}}}, 1.0);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->target_ha, 0.08, 1e-12);
  EXPECT_NEAR(f->twice_share, 0.5 / 8, 1e-12);
  // 2 x (1/4 - pi/16) of a cell, 1.34 % of the 8 cells; sampled 10 x 10 times a cell.
  EXPECT_NEAR(f->unsprayed_share, 2 * (0.25 - 3.14159265 / 16) / 8, 0.003);
  EXPECT_EQ(f->outside_ha, 0);
}

TEST(SprayFootprint, TheTargetIsCutToTheFieldBoundary) {
  grid::TaskMap map = strip(false);
  // Columns 1 and 2 of row 0 (x 10-30 m, y -10-0 m: the map's origin is its top-left corner).
  map.metadata()[kBoundaryMetadataKey] = "POLYGON ((10 -10,30 -10,30 0,10 0,10 -10))";
  const std::optional<SprayFootprint> f = sprayFootprint(map, {{{0, 0.5}, {0, 4.5}}}, 1.0);
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->cut_to_boundary);
  EXPECT_NEAR(f->target_ha, 0.02, 1e-12);
  EXPECT_EQ(f->unsprayed_share, 0);
  EXPECT_NEAR(f->outside_ha, 0.02, 1e-12);

  map.metadata()[kBoundaryMetadataKey] = "POLYGON ((10 -10,30";
  EXPECT_THROW(sprayFootprint(map, {{{0, 0.5}, {0, 4.5}}}, 1.0), InputError);
}

TEST(SprayFootprint, NoLinesLeaveTheFieldDryAndNoTargetGivesNone) {
  grid::TaskMap map = strip(false);
  const std::optional<SprayFootprint> dry = sprayFootprint(map, {}, 1.0);
  ASSERT_TRUE(dry);
  EXPECT_EQ(dry->unsprayed_share, 1);
  map.metadata()[kBoundaryMetadataKey] = "POLYGON ((100 100,110 100,110 110,100 110,100 100))";
  EXPECT_FALSE(sprayFootprint(map, {{{0, 0.5}, {0, 4.5}}}, 1.0));
}

}  // namespace
}  // namespace hcpp::geo
