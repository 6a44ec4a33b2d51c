#include "geo/render.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "grid/errors.h"
#include "grid/map_format.h"
#include "../scratch_dir.h"
#include "route_test_util.h"

namespace hcpp::geo {
namespace {

using grid::Cell;

grid::TaskMap fieldMap() {
  return grid::parseMap(testing::kFieldMapText, "field.map");
}

cv::Vec3b pixel(const Picture& picture, double x, double y) {
  const int xi = static_cast<int>(x);
  const int yi = static_cast<int>(y);
  const std::size_t at = (static_cast<std::size_t>(yi) * picture.width + xi) * 3;
  return {picture.bgr[at], picture.bgr[at + 1], picture.bgr[at + 2]};
}

// A point inside cell c, away from its grid lines and from the path through its centre.
cv::Vec3b cellPixel(const Picture& picture, const RenderLayout& layout, Cell c) {
  return pixel(picture, layout.map_x + (c.col + 0.2) * layout.cell_px,
               layout.map_y + (c.row + 0.2) * layout.cell_px);
}

// The middle of the move from a to b, where the path's colour is drawn.
cv::Vec3b midPixel(const Picture& picture, const RenderLayout& layout, Cell a, Cell b) {
  return pixel(picture, layout.map_x + ((a.col + b.col) / 2.0 + 0.5) * layout.cell_px,
               layout.map_y + ((a.row + b.row) / 2.0 + 0.5) * layout.cell_px);
}

bool near(cv::Vec3b actual, cv::Vec3b expected, int tolerance = 12) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(actual[i] - expected[i]) > tolerance) return false;
  }
  return true;
}

int brightness(cv::Vec3b v) {
  return v[0] + v[1] + v[2];
}

TEST(Render, SmallMapIsScaledUpWithPaperColours) {
  const grid::TaskMap map = fieldMap();
  const RenderOptions options;
  const RenderLayout layout = renderLayout(map, options);
  EXPECT_EQ(layout.cell_px, 40);
  EXPECT_EQ(layout.map_width, 400);
  const Picture picture = renderTaskMap(map, options);
  ASSERT_EQ(picture.width, layout.image_width);
  EXPECT_GE(picture.height, layout.map_y + layout.map_height);

  const cv::Vec3b white(255, 255, 255);
  const cv::Vec3b obstacle = cellPixel(picture, layout, {2, 6});
  const cv::Vec3b level1 = cellPixel(picture, layout, {1, 1});
  const cv::Vec3b level2 = cellPixel(picture, layout, {4, 3});
  EXPECT_EQ(cellPixel(picture, layout, {9, 0}), white);
  // Blue dominates in every class colour; obstacles darkest, then level 1, then level 2.
  for (cv::Vec3b v : {obstacle, level1, level2}) EXPECT_GT(v[0], v[2]);
  EXPECT_LT(brightness(obstacle), brightness(level1));
  EXPECT_LT(brightness(level1), brightness(level2));
  EXPECT_LT(brightness(level2), brightness(white));
  // The station star is red at its centre, the start disc green.
  const cv::Vec3b star = pixel(picture, layout.map_x + 9.5 * 40, layout.map_y + 5.5 * 40);
  EXPECT_GT(star[2], 180);
  EXPECT_LT(star[1], 80);
  const cv::Vec3b start = pixel(picture, layout.map_x + 0.5 * 40, layout.map_y + 0.5 * 40);
  EXPECT_GT(start[1], 140);
  EXPECT_LT(start[2], 80);
}

TEST(Render, RoutePathColoursFollowSegmentsAndRepeats) {
  const grid::TaskMap map = fieldMap();
  const grid::Route route = testing::walkRoute(map, testing::fieldWaypoints());
  const RenderLayout layout = renderLayout(map, {});
  const Picture picture = renderRoute(map, route, {});
  const cv::Vec3b yellow(0, 215, 255), green(40, 170, 0), red(0, 0, 230), pink(180, 105, 255);
  EXPECT_TRUE(near(midPixel(picture, layout, {1, 1}, {1, 2}), yellow));  // outbound
  EXPECT_TRUE(near(midPixel(picture, layout, {4, 4}, {4, 3}), green));   // after the recharge
  EXPECT_TRUE(near(midPixel(picture, layout, {3, 3}, {2, 2}), red));     // into a covered cell
  // The recharging move itself still belongs to the outbound flight.
  EXPECT_TRUE(near(pixel(picture, layout.map_x + 8.75 * 40, layout.map_y + 5.5 * 40), yellow));
  const Cell end = route.steps.back().cell;
  EXPECT_TRUE(
      near(pixel(picture, layout.map_x + (end.col + 0.5) * 40, layout.map_y + (end.row + 0.5) * 40),
           pink));
}

TEST(Render, LargeMapsAreCappedAndStillShowEveryClass) {
  grid::TaskMap map(600, 900, 3);
  for (int r = 0; r < 600; ++r) {
    for (int c = 0; c < 900; ++c) {
      if (c >= 300) map.set({r, c}, grid::CellClass::priority(c < 600 ? 1 : 3));
    }
  }
  RenderOptions options;
  options.max_map_px = 1200;
  const RenderLayout layout = renderLayout(map, options);
  EXPECT_LE(layout.map_width, 1200);
  EXPECT_LE(layout.map_height, 1200);
  EXPECT_DOUBLE_EQ(layout.cell_px, 1.0);  // 900 cells in 1200 px: whole pixels, no grid
  const Picture picture = renderTaskMap(map, options);
  EXPECT_EQ(cellPixel(picture, layout, {300, 100}), cv::Vec3b(255, 255, 255));
  EXPECT_LT(brightness(cellPixel(picture, layout, {300, 450})),
            brightness(cellPixel(picture, layout, {300, 800})));

  grid::TaskMap huge(3000, 2000, 1);
  huge.set({10, 10}, grid::CellClass::priority(1));
  const RenderLayout huge_layout = renderLayout(huge, options);
  EXPECT_LT(huge_layout.cell_px, 1.0);
  EXPECT_LE(huge_layout.map_height, 1200);
  EXPECT_EQ(renderTaskMap(huge, options).width, huge_layout.image_width);
}

TEST(Render, IsDeterministicAndWritesAReadablePng) {
  const grid::TaskMap map = fieldMap();
  const grid::Route route = testing::walkRoute(map, testing::fieldWaypoints());
  const Picture first = renderRoute(map, route, {});
  EXPECT_EQ(first.bgr, renderRoute(map, route, {}).bgr);
  const auto path = testing::scratchFile("hcpp_render_test.png");
  writePicture(path.string(), first);
  const cv::Mat read = cv::imread(path.string(), cv::IMREAD_COLOR);
  std::filesystem::remove(path);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, first.width);
  EXPECT_EQ(read.rows, first.height);
  EXPECT_EQ(std::vector<unsigned char>(read.data, read.data + read.total() * 3), first.bgr);
  EXPECT_THROW(writePicture("/nonexistent-folder/fig.png", first), InputError);
}

TEST(Render, WritesJpegForAJpgNameAndRefusesAnUnknownExtension) {
  const grid::TaskMap map = fieldMap();
  const Picture picture = renderTaskMap(map, {});
  const auto jpeg_path = testing::scratchFile("hcpp_render_test.JPEG");
  writePicture(jpeg_path.string(), picture);
  const cv::Mat read = cv::imread(jpeg_path.string(), cv::IMREAD_COLOR);
  std::filesystem::remove(jpeg_path);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, picture.width);
  // Lossy, but close: the mean absolute error of a quality-95 JPEG of flat colours is small.
  const cv::Mat original(picture.height, picture.width, CV_8UC3,
                         const_cast<unsigned char*>(picture.bgr.data()));
  EXPECT_LT(cv::norm(read, original, cv::NORM_L1) / static_cast<double>(original.total() * 3), 4.0);
  const auto tif_path = testing::scratchFile("hcpp_render_test.tif");
  EXPECT_THROW(writePicture(tif_path.string(), picture), InputError);
  EXPECT_FALSE(std::filesystem::exists(tif_path));
  EXPECT_THROW(checkPictureName("fig.svg", "-o"), InputError);
  EXPECT_NO_THROW(checkPictureName("fig", "-o"));
}

TEST(Render, RefusesARouteThatLeavesTheMap) {
  const grid::TaskMap map = fieldMap();
  grid::Route route = testing::walkRoute(map, testing::fieldWaypoints());
  route.steps[3].cell = {40, 40};
  EXPECT_THROW(renderRoute(map, route, {}), InputError);
}

}  // namespace
}  // namespace hcpp::geo
