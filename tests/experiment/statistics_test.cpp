// Statistics over seeds: the median and range of the comparison's tables and the moving average
// of its reward curves.
#include <gtest/gtest.h>

#include "experiment/statistics.h"

namespace hcpp::experiment {
namespace {

TEST(SeedStats, MedianAndRangeOfOddAndEvenCounts) {
  const SeedStats odd = seedStats({3, 1, 2});
  EXPECT_DOUBLE_EQ(odd.median, 2);
  EXPECT_DOUBLE_EQ(odd.min, 1);
  EXPECT_DOUBLE_EQ(odd.max, 3);
  // An even count's median is the mean of the two middle values, whatever the input order.
  const SeedStats even = seedStats({4, 1, 10, 2});
  EXPECT_DOUBLE_EQ(even.median, 3);
  EXPECT_DOUBLE_EQ(even.min, 1);
  EXPECT_DOUBLE_EQ(even.max, 10);
  const SeedStats one = seedStats({47});
  EXPECT_DOUBLE_EQ(one.median, 47);
  EXPECT_DOUBLE_EQ(one.min, 47);
  EXPECT_DOUBLE_EQ(one.max, 47);
  const SeedStats none = seedStats({});
  EXPECT_DOUBLE_EQ(none.median, 0);
  EXPECT_DOUBLE_EQ(none.min, 0);
  EXPECT_DOUBLE_EQ(none.max, 0);
}

TEST(SeedStats, TextShowsTheRangeOnlyWhenTheSeedsDiffer) {
  EXPECT_EQ(statText(seedStats({47, 47}), 0), "47");
  EXPECT_EQ(statText(seedStats({47, 51}), 0), "49 [47-51]");
  EXPECT_EQ(statText(seedStats({0.6596, 0.62, 0.64}), 4), "0.6400 [0.6200-0.6596]");
  EXPECT_EQ(statText(seedStats({0.0, 0.125}), 2, 100.0, " %"), "6.25 % [0.00-12.50]");
  EXPECT_EQ(statText(seedStats({1.0}), 1, 100.0, " %"), "100.0 %");
}

TEST(MovingAverage, AveragesOverTheWindowAndFewerAtTheStart) {
  EXPECT_EQ(movingAverage({1, 3, 5, 7}, 2), (std::vector<double>{1, 2, 4, 6}));
  EXPECT_EQ(movingAverage({2, 4, 6}, 20), (std::vector<double>{2, 3, 4}));
  EXPECT_TRUE(movingAverage({}, 20).empty());
}

}  // namespace
}  // namespace hcpp::experiment
