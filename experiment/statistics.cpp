#include "experiment/statistics.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace hcpp::experiment {

SeedStats seedStats(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  SeedStats s;
  if (values.empty()) return s;
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.min = values.front();
  s.max = values.back();
  return s;
}

std::string statText(const SeedStats& stats, int precision, double scale, const char* unit) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << stats.median * scale << unit;
  if (stats.max > stats.min) {
    out << " [" << stats.min * scale << "-" << stats.max * scale << "]";
  }
  return out.str();
}

std::vector<double> movingAverage(const std::vector<double>& values, std::size_t window) {
  std::vector<double> averages;
  averages.reserve(values.size());
  double window_sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    window_sum += values[i];
    if (i >= window) window_sum -= values[i - window];
    averages.push_back(window_sum / static_cast<double>(std::min<std::size_t>(i + 1, window)));
  }
  return averages;
}

}  // namespace hcpp::experiment
