#pragma once
// Small line plots (training reward curves like the paper's Figures 7-8) written as PNG. Plain
// vectors in, no knowledge of what is plotted.
#include <string>
#include <vector>

namespace hcpp::geo {

struct PlotSeries {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
  bool emphasised = false;  // drawn thicker (e.g. a moving average over the raw curve)
};

// Writes a width x height PNG with axes, tick labels, a legend and one line per series.
// Throws InputError when the file cannot be written.
void writeLinePlot(const std::string& path, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::vector<PlotSeries>& series,
                   int width = 900, int height = 500);

}  // namespace hcpp::geo
