#include "geo/taskmap_preview.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <fstream>

#include "geo/picture_file.h"
#include "grid/taskmap_geotiff.h"

namespace hcpp::geo {

namespace {

cv::Scalar bgr(std::uint32_t rgb) {
  return cv::Scalar(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff);
}

cv::Mat taskMapPreviewImage(const grid::TaskMap& map, int max_px) {
  // Whole pixels per cell keep cells square; very large maps drop to one pixel per cell.
  const int cell_px = std::max(1, std::min(40, max_px / std::max(map.rows(), map.cols())));
  cv::Mat image(map.rows() * cell_px, map.cols() * cell_px, CV_8UC3);
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) {
      const std::uint8_t code = map.codes()[map.index({r, c})];
      cv::rectangle(image, cv::Rect(c * cell_px, r * cell_px, cell_px, cell_px),
                    bgr(grid::taskMapColour(code, map.levels())), cv::FILLED);
    }
  }
  const int marker = std::max(11, 2 * cell_px);
  auto centre = [&](grid::Cell c) {
    return cv::Point(c.col * cell_px + cell_px / 2, c.row * cell_px + cell_px / 2);
  };
  // The start first, larger, so a start on a station shows as a green disc behind the star.
  cv::circle(image, centre(map.start()), std::max(4, marker * 2 / 3),
             bgr(grid::taskMapColour(grid::kTiffStart, 1)), cv::FILLED);
  for (grid::Cell s : map.stations()) {
    cv::drawMarker(image, centre(s), bgr(grid::taskMapColour(grid::kTiffStation, 1)),
                   cv::MARKER_STAR, marker, std::max(1, marker / 5));
  }
  return image;
}

}  // namespace

void writeTaskMapPreview(const std::string& path, const grid::TaskMap& map, int max_px) {
  writeImageFile(path, taskMapPreviewImage(map, max_px));
}

}  // namespace hcpp::geo
