#include "grid/map_format.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "grid/errors.h"

namespace hcpp::grid {
namespace {

std::string errorOf(const std::string& text) {
  try {
    parseMap(text, "t.map");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MapFormat, ParsesClassesStationsAndStart) {
  const TaskMap map = parseMap(
      "..1#\n"
      "S22C\n"
      "3..C\n",
      "t.map");
  EXPECT_EQ(map.rows(), 3);
  EXPECT_EQ(map.cols(), 4);
  EXPECT_EQ(map.levels(), 3);
  EXPECT_EQ(map.level({0, 2}), 1);
  EXPECT_TRUE(map.isObstacle({0, 3}));
  EXPECT_EQ(map.level({1, 1}), 2);
  EXPECT_EQ(map.level({2, 0}), 3);
  // S without a station: the start, a non-task cell.
  EXPECT_EQ(map.start(), (Cell{1, 0}));
  ASSERT_EQ(map.stations().size(), 2u);
  EXPECT_EQ(map.stations()[0], (Cell{1, 3}));
  EXPECT_EQ(map.stations()[1], (Cell{2, 3}));
  EXPECT_FALSE(map.isTask({1, 3}));
  const ClassCounts counts = map.counts();
  EXPECT_EQ(counts.per_level, (std::vector<int>{1, 2, 1}));
  EXPECT_EQ(counts.obstacle, 1);
  EXPECT_EQ(counts.non_task, 12 - 5);
}

TEST(MapFormat, TaskCellInTheTopLeftCorner) {
  const TaskMap map = parseMap("1S\n", "t.map");
  EXPECT_EQ(map.level({0, 0}), 1);
  EXPECT_EQ(map.start(), (Cell{0, 1}));
}

TEST(MapFormat, StartOnStation) {
  const TaskMap map = parseMap("B1\n", "t.map");
  EXPECT_EQ(map.start(), (Cell{0, 0}));
  EXPECT_TRUE(map.isStation({0, 0}));
}

TEST(MapFormat, HeadersSetGeoReference) {
  const TaskMap map = parseMap(
      "cell_size 20\n"
      "crs EPSG:32651\n"
      "origin 500000 4800000.5\n"
      "S1\n",
      "t.map");
  EXPECT_DOUBLE_EQ(map.geo().cell_size, 20.0);
  EXPECT_DOUBLE_EQ(map.geo().origin_x, 500000.0);
  EXPECT_DOUBLE_EQ(map.geo().origin_y, 4800000.5);
  EXPECT_NE(map.geo().crs_wkt.find("UTM zone 51N"), std::string::npos);
  EXPECT_EQ(crsShortName(map.geo().crs_wkt), "EPSG:32651");
  const PointXY centre = map.geo().cellCenter({0, 1});
  EXPECT_DOUBLE_EQ(centre.x, 500030.0);
  EXPECT_DOUBLE_EQ(centre.y, 4799990.5);
}

TEST(MapFormat, DeclaredLevelsAboveTheHighestUsed) {
  const TaskMap map = parseMap("levels 3\nS1\n", "t.map");
  EXPECT_EQ(map.levels(), 3);
  EXPECT_EQ(map.counts().per_level, (std::vector<int>{1, 0, 0}));
}

TEST(MapFormat, RoundTripIsByteForByte) {
  const std::string text =
      "cell_size 20\n"
      "crs EPSG:32651\n"
      "origin 500000 4800000\n"
      "levels 4\n"
      "..11#.\n"
      "B.22C.\n"
      "3...#.\n";
  const TaskMap map = parseMap(text, "t.map");
  EXPECT_EQ(formatMap(map), text);
  EXPECT_EQ(parseMap(formatMap(map), "again.map"), map);
}

TEST(MapFormat, AcceptsCrlfAndTrailingBlankLines) {
  const TaskMap map = parseMap("S1\r\n.2\r\n\r\n\n", "t.map");
  EXPECT_EQ(map.rows(), 2);
  EXPECT_EQ(map.levels(), 2);
}

TEST(MapFormat, UnequalRowsNameTheLine) {
  EXPECT_EQ(errorOf("S1.\n11\n"),
            "t.map:2: row has 2 cells but the first row (line 1) has 3; all rows must be the "
            "same length");
}

TEST(MapFormat, UnknownCharacterNamesLineAndColumn) {
  EXPECT_EQ(errorOf("cell_size 5\nS1.\n1x.\n"), "t.map:3:2: unknown character 'x'; use . 1-5 # C S B");
  EXPECT_EQ(errorOf("S16\n"), "t.map:1:3: unknown character '6'; use . 1-5 # C S B");
  EXPECT_NE(errorOf("S1 \n").find("t.map:1:3: unknown character ' ' (space)"), std::string::npos);
}

TEST(MapFormat, NoTaskCellIsAnError) {
  EXPECT_EQ(errorOf("S..\n#C.\n"), "t.map:1: no task cell; mark at least one cell 1-5");
}

TEST(MapFormat, SecondStartIsAnError) {
  EXPECT_EQ(errorOf("S1.\n..B\n"),
            "t.map:2:3: second start cell; the first is at line 1 column 1; keep one S or B");
}

TEST(MapFormat, MissingStartIsAnError) {
  EXPECT_EQ(errorOf("C1\n"), "t.map:1: no start cell; mark one cell S (or B on a station)");
}

TEST(MapFormat, HeaderErrors) {
  EXPECT_EQ(errorOf("colour red\nS1\n"),
            "t.map:1:1: unknown header key 'colour' (known: cell_size, crs, origin, levels)");
  EXPECT_EQ(errorOf("cell_size -2\nS1\n"),
            "t.map:1: cell_size needs one positive number of metres, at most 1000000");
  EXPECT_EQ(errorOf("cell_size inf\nS1\n"),
            "t.map:1: cell_size needs one positive number of metres, at most 1000000");
  const std::string origin_error =
      "t.map:1: origin needs two numbers: X Y of the top-left corner, each within +-1e9";
  EXPECT_EQ(errorOf("origin 1\nS1\n"), origin_error);
  // Fuzzing finding: a NaN origin was accepted, and the map did not read back equal to itself.
  // A huge one (issue 16) was accepted until an export quoted it with 300 digits.
  for (const char* xy : {"6 nan", "nan 6", "inf 0", "0 -inf", "1e300 0", "0 -1.000001e9"}) {
    EXPECT_EQ(errorOf(std::string("origin ") + xy + "\nS1\n"), origin_error) << xy;
  }
  EXPECT_NO_THROW(parseMap("origin -1e9 1e9\nS1\n", "t.map"));
  EXPECT_EQ(errorOf("levels 2\nS13\n"), "t.map:1: levels 2 but the grid uses level 3");
  // Fuzzing finding: a level count beyond int was cast to int before the range check (UB).
  for (const char* k : {"1e300", "-1e300", "nan", "inf", "2.5", "0"}) {
    EXPECT_EQ(errorOf(std::string("levels ") + k + "\nS1\n"),
              "t.map:1: levels needs a whole number from 1 to 5")
        << k;
  }
  EXPECT_NE(errorOf("crs EPSG:999999\nS1\n").find("t.map:1: CRS 'EPSG:999999' is not understood"),
            std::string::npos);
  EXPECT_EQ(errorOf("S1\ncell_size 3\n"), "t.map:2:1: header line after the grid rows; move it to the top");
}

// Fuzzing finding: GDAL took a crs value naming a file (or a URL) as a definition and read it.
// A map file must not make hcpp read other files or go online; EPSG codes and WKT still work.
TEST(MapFormat, CrsNamingAFileIsRefusedNotRead) {
  const std::string prj = ::testing::TempDir() + "map_format_test_crs.prj";
  {
    std::ofstream out(prj);
    out << crsToWkt("EPSG:32651", "test");
  }
  EXPECT_NE(errorOf("crs " + prj + "\nS1\n").find("is not understood"), std::string::npos);
  EXPECT_NE(errorOf("crs /vsicurl/http://127.0.0.1:9/x.prj\nS1\n").find("is not understood"),
            std::string::npos);
  std::remove(prj.c_str());
  const TaskMap wkt = parseMap("crs " + crsToWkt("EPSG:32651", "test") + "\nS1\n", "t.map");
  EXPECT_EQ(crsShortName(wkt.geo().crs_wkt), "EPSG:32651");
}

TEST(MapFormat, EmptyAndBrokenGrids) {
  EXPECT_EQ(errorOf("cell_size 3\n"), "t.map:1: no grid rows; the map needs at least one row of cells");
  EXPECT_EQ(errorOf("S1\n\n11\n"), "t.map:2: blank line inside the grid; remove it");
}

TEST(MapFormat, ReadMissingFileNamesIt) {
  try {
    readMapFile("/nonexistent/x.map");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.map: file not found; check the path");
  }
}

}  // namespace
}  // namespace hcpp::grid
