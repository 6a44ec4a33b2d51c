#include "geo/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geo/export_legs.h"
#include "geo/picture_file.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

// Colours in OpenCV's B, G, R order, chosen after the paper's Figures 5-6.
const cv::Scalar kObstacle(107, 48, 8);      // dark navy
const cv::Scalar kFirstLevel(189, 130, 49);  // priority I: medium blue
const cv::Scalar kLastLevel(239, 219, 198);  // the lowest priority: pale blue
const cv::Scalar kNonTask(255, 255, 255);
const cv::Scalar kGridLine(175, 175, 175);
const cv::Scalar kStation(30, 30, 220);       // red star
const cv::Scalar kStart(40, 170, 0);          // green circle
const cv::Scalar kEnd(180, 105, 255);         // pink circle
const cv::Scalar kOutbound(0, 215, 255);      // yellow
const cv::Scalar kAfterRecharge(40, 170, 0);  // green
const cv::Scalar kRepeat(0, 0, 230);          // red
const cv::Scalar kOutline(40, 40, 40);
const cv::Scalar kText(20, 20, 20);
const cv::Scalar kBackground(255, 255, 255);

constexpr int kMargin = 12;
constexpr int kLegendWidth = 210;
constexpr int kLegendRow = 24;
constexpr int kCaptionLine = 20;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.48;

const char* kRoman[] = {"I", "II", "III", "IV", "V"};

cv::Scalar levelColour(int level, int levels) {
  if (levels <= 1) return kFirstLevel;
  const double t = static_cast<double>(level - 1) / (levels - 1);
  return kFirstLevel * (1.0 - t) + kLastLevel * t;
}

cv::Vec3b toVec(const cv::Scalar& s) {
  return {static_cast<uchar>(s[0]), static_cast<uchar>(s[1]), static_cast<uchar>(s[2])};
}

cv::Scalar cellColour(const grid::TaskMap& map, grid::Cell c) {
  if (map.isObstacle(c)) return kObstacle;
  if (map.isTask(c)) return levelColour(map.level(c), map.levels());
  return kNonTask;
}

cv::Scalar stepColour(const grid::Route& route, std::size_t i) {
  if (route.steps[i].event == grid::StepEvent::Repeat) return kRepeat;
  return flownSegment(route, i) == 0 ? kOutbound : kAfterRecharge;
}

// OpenCV draws with fixed-point coordinates; 4 fractional bits keep cell centres exact for
// fractional cell sizes on large maps.
constexpr int kShift = 4;
cv::Point fixedPoint(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * (1 << kShift))),
          static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

struct Canvas {
  cv::Mat image;
  RenderLayout layout;
  int marker_radius = 4;
  int line_thickness = 1;

  cv::Point2d centre(grid::Cell c) const {
    return {layout.map_x + (c.col + 0.5) * layout.cell_px,
            layout.map_y + (c.row + 0.5) * layout.cell_px};
  }
};

void drawStar(cv::Mat& image, cv::Point2d centre, double radius, const cv::Scalar& colour) {
  std::vector<cv::Point> points;
  for (int i = 0; i < 10; ++i) {
    const double r = (i % 2 == 0) ? radius : radius * 0.45;
    const double angle = -CV_PI / 2 + i * CV_PI / 5;
    points.push_back(fixedPoint({centre.x + r * std::cos(angle), centre.y + r * std::sin(angle)}));
  }
  const std::vector<std::vector<cv::Point>> polygons{points};
  cv::fillPoly(image, polygons, colour, cv::LINE_AA, kShift);
  cv::polylines(image, polygons, true, kOutline, 1, cv::LINE_AA, kShift);
}

void drawDisc(cv::Mat& image, cv::Point2d centre, double radius, const cv::Scalar& colour) {
  const int r = static_cast<int>(std::lround(radius * (1 << kShift)));
  cv::circle(image, fixedPoint(centre), r, colour, cv::FILLED, cv::LINE_AA, kShift);
  cv::circle(image, fixedPoint(centre), r, kOutline, 1, cv::LINE_AA, kShift);
}

void drawSegment(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour,
                 int thickness) {
  cv::line(image, fixedPoint(a), fixedPoint(b), colour, thickness, cv::LINE_AA, kShift);
}

Canvas makeCanvas(const grid::TaskMap& map, const RenderOptions& options) {
  Canvas canvas;
  canvas.layout = renderLayout(map, options);
  const RenderLayout& layout = canvas.layout;
  canvas.image = cv::Mat(layout.image_height, layout.image_width, CV_8UC3, kBackground);
  canvas.marker_radius = std::max(5, static_cast<int>(std::lround(layout.cell_px * 0.32)));
  canvas.line_thickness = std::max(2, static_cast<int>(std::lround(layout.cell_px * 0.12)));

  // One pixel per cell, scaled up with nearest-neighbour so every cell is a crisp block (and
  // shrunk with area averaging when the map has more cells than the picture has pixels).
  cv::Mat cells(map.rows(), map.cols(), CV_8UC3);
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) cells.at<cv::Vec3b>(r, c) = toVec(cellColour(map, {r, c}));
  }
  cv::Mat scaled;
  cv::resize(cells, scaled, cv::Size(layout.map_width, layout.map_height), 0, 0,
             layout.cell_px >= 1 ? cv::INTER_NEAREST : cv::INTER_AREA);
  scaled.copyTo(
      canvas.image(cv::Rect(layout.map_x, layout.map_y, layout.map_width, layout.map_height)));

  if (layout.cell_px >= options.min_cell_px_for_grid) {
    for (int r = 0; r <= map.rows(); ++r) {
      const int y = layout.map_y + static_cast<int>(std::lround(r * layout.cell_px));
      cv::line(canvas.image, {layout.map_x, y}, {layout.map_x + layout.map_width, y}, kGridLine);
    }
    for (int c = 0; c <= map.cols(); ++c) {
      const int x = layout.map_x + static_cast<int>(std::lround(c * layout.cell_px));
      cv::line(canvas.image, {x, layout.map_y}, {x, layout.map_y + layout.map_height}, kGridLine);
    }
  }
  cv::rectangle(
      canvas.image,
      cv::Rect(layout.map_x - 1, layout.map_y - 1, layout.map_width + 2, layout.map_height + 2),
      kOutline);
  return canvas;
}

void drawStationsAndStart(Canvas& canvas, const grid::TaskMap& map, grid::Cell start) {
  for (grid::Cell s : map.stations()) {
    drawStar(canvas.image, canvas.centre(s), canvas.marker_radius * 1.45, kStation);
  }
  drawDisc(canvas.image, canvas.centre(start), canvas.marker_radius, kStart);
}

void drawRoute(Canvas& canvas, const grid::Route& route) {
  // Dark outline first, then the colours, so yellow stays visible on pale cells.
  grid::Cell at = route.start;
  for (const grid::RouteStep& step : route.steps) {
    drawSegment(canvas.image, canvas.centre(at), canvas.centre(step.cell), kOutline,
                canvas.line_thickness + 2);
    at = step.cell;
  }
  at = route.start;
  for (std::size_t i = 0; i < route.steps.size(); ++i) {
    drawSegment(canvas.image, canvas.centre(at), canvas.centre(route.steps[i].cell),
                stepColour(route, i), canvas.line_thickness);
    at = route.steps[i].cell;
  }
}

void putText(cv::Mat& image, const std::string& text, cv::Point origin) {
  cv::putText(image, text, origin, kFont, kFontScale, kText, 1, cv::LINE_AA);
}

struct LegendEntry {
  enum class Shape { Swatch, Star, Disc, Line } shape;
  cv::Scalar colour;
  std::string label;
};

std::vector<LegendEntry> legendEntries(const grid::TaskMap& map, bool with_route) {
  using Shape = LegendEntry::Shape;
  std::vector<LegendEntry> entries;
  entries.push_back({Shape::Swatch, kObstacle, "Obstacle"});
  for (int k = 1; k <= map.levels(); ++k) {
    entries.push_back(
        {Shape::Swatch, levelColour(k, map.levels()), std::string("Priority ") + kRoman[k - 1]});
  }
  entries.push_back({Shape::Swatch, kNonTask, "Non-task"});
  entries.push_back({Shape::Star, kStation, "Charging station"});
  entries.push_back({Shape::Disc, kStart, "Start"});
  if (with_route) {
    entries.push_back({Shape::Disc, kEnd, "End"});
    entries.push_back({Shape::Line, kOutbound, "Outbound path"});
    entries.push_back({Shape::Line, kAfterRecharge, "Path after recharge"});
    entries.push_back({Shape::Line, kRepeat, "Repeated cell"});
  }
  return entries;
}

int legendHeight(const grid::TaskMap& map, bool with_route) {
  return kLegendRow * (static_cast<int>(legendEntries(map, with_route).size()) + 1);
}

void drawLegend(Canvas& canvas, const grid::TaskMap& map, bool with_route) {
  const int x = canvas.layout.map_x + canvas.layout.map_width + kMargin * 2;
  int y = canvas.layout.map_y;
  putText(canvas.image, "Legend", {x, y + 15});
  y += kLegendRow;
  for (const LegendEntry& entry : legendEntries(map, with_route)) {
    const cv::Point2d mid(x + 14, y + kLegendRow / 2.0 - 2);
    switch (entry.shape) {
      case LegendEntry::Shape::Swatch:
        cv::rectangle(canvas.image, cv::Rect(x + 4, y + 2, 20, 16), entry.colour, cv::FILLED);
        cv::rectangle(canvas.image, cv::Rect(x + 4, y + 2, 20, 16), kOutline);
        break;
      case LegendEntry::Shape::Star:
        drawStar(canvas.image, mid, 9, entry.colour);
        break;
      case LegendEntry::Shape::Disc:
        drawDisc(canvas.image, mid, 6, entry.colour);
        break;
      case LegendEntry::Shape::Line:
        drawSegment(canvas.image, {mid.x - 11, mid.y}, {mid.x + 11, mid.y}, kOutline, 6);
        drawSegment(canvas.image, {mid.x - 11, mid.y}, {mid.x + 11, mid.y}, entry.colour, 4);
        break;
    }
    putText(canvas.image, entry.label, {x + 34, y + 15});
    y += kLegendRow;
  }
}

// Splits "a | b | c" into lines no wider than `width` pixels, breaking only at the separators.
std::vector<std::string> wrapCaption(const std::vector<std::string>& parts, int width) {
  std::vector<std::string> lines;
  std::string line;
  for (const std::string& part : parts) {
    const std::string candidate = line.empty() ? part : line + "  |  " + part;
    int baseline = 0;
    if (!line.empty() &&
        cv::getTextSize(candidate, kFont, kFontScale, 1, &baseline).width > width) {
      lines.push_back(line);
      line = part;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string formatNumber(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::vector<std::string> mapCaptionParts(const grid::TaskMap& map) {
  const grid::ClassCounts counts = map.counts();
  std::vector<std::string> parts;
  parts.push_back(std::to_string(map.rows()) + " x " + std::to_string(map.cols()) + " cells of " +
                  formatNumber("%g", map.geo().cell_size) + " m");
  std::string levels = "task cells " + std::to_string(counts.task()) + " (" +
                       formatNumber("%.2f", map.hectares(counts.task())) + " ha):";
  for (int k = 1; k <= map.levels(); ++k) {
    levels += std::string(" ") + kRoman[k - 1] + " " + std::to_string(counts.per_level[k - 1]);
  }
  parts.push_back(levels);
  parts.push_back("obstacles " + std::to_string(counts.obstacle));
  parts.push_back("stations " + std::to_string(map.stations().size()));
  return parts;
}

std::vector<std::string> routeCaptionParts(const grid::Route& route) {
  const grid::RouteMetrics& m = route.metrics;
  std::vector<std::string> parts;
  // A repaired route names every planner that flew it ("moe-d3qn + tsp").
  std::string planners = route.planner;
  for (std::size_t i = 1; i < route.planners.size(); ++i) planners += " + " + route.planners[i];
  parts.push_back("planner " + planners + ", " + grid::routeStatusName(route.status));
  parts.push_back("path length " + std::to_string(m.path_length) + " steps");
  parts.push_back("covered " + std::to_string(m.covered) + "/" + std::to_string(m.task_cells) +
                  formatNumber(" (%.1f %%)", m.coverage_rate * 100));
  parts.push_back("coverage efficiency " + formatNumber("%.4f", m.coverage_efficiency));
  parts.push_back("redundancy " + formatNumber("%.2f %%", m.redundancy_rate * 100) + " (" +
                  std::to_string(m.repeats) + " repeats)");
  parts.push_back("recharges " + std::to_string(m.recharges));
  parts.push_back("energy " + formatNumber("%.1f", m.energy_used));
  parts.push_back("distance " + formatNumber("%.0f m", m.distance_m));
  parts.push_back("priority violations " + std::to_string(m.priority_violations));
  return parts;
}

std::vector<std::string> captionLines(const grid::TaskMap& map, const grid::Route* route,
                                      const RenderOptions& options, int width) {
  if (!options.caption) return {};
  std::vector<std::string> parts;
  if (!options.title.empty()) parts.push_back(options.title);
  const std::vector<std::string> body = route ? routeCaptionParts(*route) : mapCaptionParts(map);
  parts.insert(parts.end(), body.begin(), body.end());
  return wrapCaption(parts, width);
}

Picture toPicture(const cv::Mat& image) {
  Picture picture;
  picture.width = image.cols;
  picture.height = image.rows;
  picture.bgr.assign(image.data, image.data + image.total() * image.elemSize());
  return picture;
}

// Lays out, draws the map, the route if any, the legend and the caption.
Picture render(const grid::TaskMap& map, const grid::Route* route, const RenderOptions& options) {
  RenderOptions adjusted = options;
  Canvas canvas = makeCanvas(map, adjusted);
  const RenderLayout& layout = canvas.layout;
  // The layout was computed without knowing the caption and legend; grow the canvas to fit.
  const std::vector<std::string> caption =
      captionLines(map, route, options, layout.image_width - 2 * kMargin);
  const int legend_bottom = options.legend ? layout.map_y + legendHeight(map, route) : 0;
  const int body_bottom = std::max(layout.map_y + layout.map_height, legend_bottom);
  const int caption_height =
      caption.empty() ? 0 : kMargin + kCaptionLine * static_cast<int>(caption.size());
  const int height = body_bottom + caption_height + kMargin;
  if (height > canvas.image.rows) {
    cv::copyMakeBorder(canvas.image, canvas.image, 0, height - canvas.image.rows, 0, 0,
                       cv::BORDER_CONSTANT, kBackground);
  }
  canvas.layout.image_height = canvas.image.rows;

  if (route) drawRoute(canvas, *route);
  drawStationsAndStart(canvas, map, route ? route->start : map.start());
  if (route) {
    const grid::Cell end = route->steps.empty() ? route->start : route->steps.back().cell;
    // A route that ends where it began (back on its station) keeps a green ring visible.
    const double radius = end == route->start ? canvas.marker_radius * 0.6 : canvas.marker_radius;
    drawDisc(canvas.image, canvas.centre(end), radius, kEnd);
  }
  if (options.legend) drawLegend(canvas, map, route != nullptr);
  int y = body_bottom + kMargin + 14;
  for (const std::string& line : caption) {
    putText(canvas.image, line, {kMargin, y});
    y += kCaptionLine;
  }
  return toPicture(canvas.image);
}

}  // namespace

RenderLayout renderLayout(const grid::TaskMap& map, const RenderOptions& options) {
  RenderLayout layout;
  const int longest = std::max(map.rows(), map.cols());
  double cell_px =
      std::min<double>(options.max_cell_px, static_cast<double>(options.max_map_px) / longest);
  // Whole pixels per cell keep grid lines and cell blocks even; only maps too large for one
  // pixel per cell keep a fractional (area-averaged) scale.
  if (cell_px >= 1) cell_px = std::floor(cell_px);
  layout.cell_px = cell_px;
  layout.map_x = kMargin;
  layout.map_y = kMargin;
  layout.map_width = std::max(1, static_cast<int>(std::lround(map.cols() * cell_px)));
  layout.map_height = std::max(1, static_cast<int>(std::lround(map.rows() * cell_px)));
  layout.image_width =
      layout.map_x + layout.map_width + kMargin + (options.legend ? kLegendWidth + kMargin : 0);
  layout.image_height = layout.map_y + layout.map_height + kMargin;
  return layout;
}

Picture renderTaskMap(const grid::TaskMap& map, const RenderOptions& options) {
  return render(map, nullptr, options);
}

Picture renderRoute(const grid::TaskMap& map, const grid::Route& route,
                    const RenderOptions& options) {
  checkRouteFitsMap(map, route, "route");
  return render(map, &route, options);
}

void writePicture(const std::string& path, const Picture& picture) {
  if (picture.width <= 0 || picture.height <= 0 ||
      picture.bgr.size() != static_cast<std::size_t>(picture.width) * picture.height * 3) {
    throw InputError(path + ": nothing to write (empty picture)");
  }
  writeImageFile(path, cv::Mat(picture.height, picture.width, CV_8UC3,
                               const_cast<unsigned char*>(picture.bgr.data())));
}

}  // namespace hcpp::geo
