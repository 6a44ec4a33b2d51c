#include "geo/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "geo/picture_file.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}};

std::string label(double v) {
  char text[32];
  std::snprintf(text, sizeof text, std::fabs(v) >= 1000 ? "%.0f" : "%.4g", v);
  return text;
}

}  // namespace

void writeLinePlot(const std::string& path, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::vector<PlotSeries>& series, int width,
                   int height) {
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    for (double v : s.x) x0 = std::min(x0, v), x1 = std::max(x1, v);
    for (double v : s.y) y0 = std::min(y0, v), y1 = std::max(y1, v);
  }
  if (x0 > x1) x0 = 0, x1 = 1;
  if (y0 > y1) y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  const int left = 80, right = 20, top = 40, bottom = 60;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (width - left - right); };
  const auto py = [&](double y) { return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom); };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (int i = 0; i <= 5; ++i) {
    const double fx = x0 + (x1 - x0) * i / 5, fy = y0 + (y1 - y0) * i / 5;
    cv::line(image, {int(px(fx)), top}, {int(px(fx)), height - bottom}, grey, 1);
    cv::line(image, {left, int(py(fy))}, {width - right, int(py(fy))}, grey, 1);
    cv::putText(image, label(fx), {int(px(fx)) - 15, height - bottom + 18},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    cv::putText(image, label(fy), {5, int(py(fy)) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, {left, top}, {width - right, height - bottom}, black, 1);
  cv::putText(image, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(image, x_label, {width / 2 - 40, height - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black,
              1, cv::LINE_AA);
  cv::putText(image, y_label, {5, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& line = series[s];
    const cv::Scalar colour = kColours[s % 6];
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < std::min(line.x.size(), line.y.size()); ++i) {
      points.emplace_back(int(std::lround(px(line.x[i]))), int(std::lround(py(line.y[i]))));
    }
    if (points.size() > 1) {
      cv::polylines(image, points, false, colour, line.emphasised ? 2 : 1, cv::LINE_AA);
    }
    const int ly = top + 18 + 18 * static_cast<int>(s);
    cv::line(image, {width - right - 180, ly - 4}, {width - right - 155, ly - 4}, colour, 2);
    cv::putText(image, line.name, {width - right - 150, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                black, 1, cv::LINE_AA);
  }
  writeImageFile(path, image);
}

}  // namespace hcpp::geo
