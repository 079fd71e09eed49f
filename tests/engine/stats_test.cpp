#include "engine/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mimi {
namespace {

TEST(Stats, MeanAndStandardError) {
  EXPECT_DOUBLE_EQ(mean({1, 2, 3, 6}), 3.0);
  EXPECT_TRUE(std::isnan(mean({})));
  EXPECT_NEAR(standard_error({1, 2, 3, 6}), std::sqrt(14.0 / 3.0 / 4.0), 1e-12);
  EXPECT_TRUE(std::isnan(standard_error({1})));
}

TEST(Stats, SpearmanOfMonotoneAndReversedData) {
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {10, 20, 25, 100}), 1.0);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
}

TEST(Stats, SpearmanWithTiesUsesAverageRanks) {
  // ranks a: 1, 2.5, 2.5, 4; b: 1, 2, 3, 4 -> Pearson of the ranks.
  const double r = spearman({1, 2, 2, 3}, {1, 2, 3, 4});
  EXPECT_NEAR(r, 4.5 / std::sqrt(4.5 * 5.0), 1e-12);
}

TEST(Stats, PercentileInterpolates) {
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2, 4}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile({5}, 0.95), 5.0);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
}

TEST(Stats, EvenOddMeansSplitAlternately) {
  const auto halves = even_odd_means({1, 10, 3, 20, 5});
  ASSERT_TRUE(halves.has_value());
  EXPECT_DOUBLE_EQ(halves->first, 3.0);    // (1 + 3 + 5) / 3
  EXPECT_DOUBLE_EQ(halves->second, 15.0);  // (10 + 20) / 2
  EXPECT_FALSE(even_odd_means({7}).has_value());
  EXPECT_FALSE(even_odd_means({}).has_value());
}

TEST(Stats, SecondsToGoFollowTheSessionsPace) {
  EXPECT_FALSE(seconds_to_go(30, 2, 100).has_value());  // too early to say
  EXPECT_DOUBLE_EQ(*seconds_to_go(60, 4, 10), 150.0);   // 15 s an episode
  EXPECT_DOUBLE_EQ(*seconds_to_go(60, 4, 0), 0.0);
}

TEST(Stats, SpearmanUndefinedCases) {
  EXPECT_TRUE(std::isnan(spearman({1}, {1})));
  EXPECT_TRUE(std::isnan(spearman({1, 2}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(spearman({1, 1, 1}, {1, 2, 3})));
}

}  // namespace
}  // namespace mimi
