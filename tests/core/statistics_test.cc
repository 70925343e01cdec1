#include <gtest/gtest.h>

#include <vector>

#include "core/base/statistics.h"

namespace ulysse {
namespace {

TEST(Statistics, PercentileInterpolatesBetweenRanks) {
  const std::vector<double> v = {4, 1, 3, 2};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 4);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 2.5);   // the middle pair's mean
  EXPECT_DOUBLE_EQ(Percentile(v, 0.95), 3.85);  // 95 % of the way: rank 2.85
  EXPECT_DOUBLE_EQ(Median(v), 2.5);
  EXPECT_DOUBLE_EQ(Median({5, 1, 3}), 3);
  EXPECT_DOUBLE_EQ(Percentile(v, 2.0), 4);    // clamped, never out of range
  EXPECT_DOUBLE_EQ(Percentile(v, -1.0), 1);
}

TEST(Statistics, MeanAndMax) {
  EXPECT_DOUBLE_EQ(Mean({1, 2, 6}), 3);
  EXPECT_DOUBLE_EQ(Max({1, 7, 6}), 7);
  EXPECT_DOUBLE_EQ(Max({-3, -1}), -1);
}

TEST(Statistics, AnEmptySampleGivesZero) {
  EXPECT_EQ(Percentile({}, 0.5), 0);
  EXPECT_EQ(Median({}), 0);
  EXPECT_EQ(Mean({}), 0);
  EXPECT_EQ(Max({}), 0);
}

}  // namespace
}  // namespace ulysse
