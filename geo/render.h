#pragma once
// Pictures of task maps and routes in the style of the paper's Figures 5-6 (Fu et al. 2025):
// dark blue obstacles, priority levels in progressively lighter blues, white non-task ground,
// red stars for charging stations, a green circle at the start and a pink one at the end, the
// outbound path yellow, paths after a recharge green and moves into repeated cells red.
//
// The header is free of OpenCV types so that cli/ and other callers need not see OpenCV.
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"

namespace hcpp::geo {

struct RenderOptions {
  // Pixels per cell for small maps; large maps get fewer so the map area fits max_map_px.
  int max_cell_px = 40;
  // Longest side of the map area in pixels; the legend and caption are added around it.
  int max_map_px = 1600;
  // Grid lines are drawn only when cells are at least this many pixels wide (below that they
  // would hide the cells).
  int min_cell_px_for_grid = 6;
  bool legend = true;
  bool caption = true;
  // First caption line, e.g. the map's file name; empty for none.
  std::string title;
};

// Where the map sits in the picture: cell (r, c) covers the pixels
// [map_x + c * cell_px, map_x + (c + 1) * cell_px) x [map_y + r * cell_px, ...).
struct RenderLayout {
  double cell_px = 0;  // may be below 1 for maps larger than max_map_px cells
  int map_x = 0;
  int map_y = 0;
  int map_width = 0;
  int map_height = 0;
  int image_width = 0;
  int image_height = 0;
};

RenderLayout renderLayout(const grid::TaskMap& map, const RenderOptions& options);

// An 8-bit picture, 3 channels in B, G, R order (OpenCV's), row-major.
struct Picture {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> bgr;
};

// The task map alone (cells, stations, start, grid, legend, caption with the class counts).
// Reused by `hcpp taskmap --preview`.
Picture renderTaskMap(const grid::TaskMap& map, const RenderOptions& options = {});

// The task map with the route drawn over it and its metrics in the caption. Throws InputError
// when the route does not fit the map (a cell outside it or a step that is not a move).
Picture renderRoute(const grid::TaskMap& map, const grid::Route& route,
                    const RenderOptions& options = {});

// Throws InputError (naming `option` when given) unless writePicture can write a file of that
// name: .png, .jpg, .jpeg, or no extension. Lets a command refuse the name before any work.
void checkPictureName(const std::string& path, const std::string& option = "");

// Writes a picture through grid::writeTextAtomically, as JPEG when the name ends in .jpg or
// .jpeg and as PNG otherwise; throws InputError for any other extension (.tif, .svg, ...) or on
// failure.
void writePicture(const std::string& path, const Picture& picture);

}  // namespace hcpp::geo
