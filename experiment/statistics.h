#pragma once
// Statistics over the seeds of one experiment row (`hcpp compare`): the median and the range, as
// the paper reports them, and the moving average its reward curves are drawn with.
#include <cstddef>
#include <string>
#include <vector>

namespace hcpp::experiment {

struct SeedStats {
  double median = 0;  // of an even count, the mean of the two middle values
  double min = 0;
  double max = 0;
};

// All zero for no values.
SeedStats seedStats(std::vector<double> values);

// "median unit [min-max]" with `precision` decimals, each value times `scale` (100 for a
// percentage); the range only when the seeds differ: "47", "0.6596 [0.6200-0.6596]",
// "3.23 % [0.00-3.23]".
std::string statText(const SeedStats& stats, int precision, double scale = 1.0,
                     const char* unit = "");

// values[i] averaged with the up to window - 1 values before it (fewer at the start).
std::vector<double> movingAverage(const std::vector<double>& values, std::size_t window);

}  // namespace hcpp::experiment
