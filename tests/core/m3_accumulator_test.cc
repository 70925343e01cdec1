#include "core/tracking/accumulator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ulysse {
namespace {

TEST(PoseAccumulator, EmptyHasNoPeak) {
  PoseAccumulator acc({1, 3, 5}, {2, 2, 2, 0.1, 0.1, 0.1});
  EXPECT_FALSE(acc.FindPeak().valid);
  EXPECT_FALSE(acc.HasClearPeak(1, 1.0));
}

TEST(PoseAccumulator, PeakIsTheDenseClusterAndItsMean) {
  PoseAccumulator acc({1, 3, 5}, {2, 2, 2, 0.1, 0.1, 0.1});
  // Cluster near (ry 3, tx 0.25, tz -0.4), spread over neighbouring cells.
  int tag = 0;
  for (double d : {-0.6, -0.3, 0.0, 0.3, 0.6}) {
    acc.Add({0, 3 + d, 0, 0.25 + d * 0.05, 0, -0.4 - d * 0.05}, tag++);
  }
  // Scattered outliers, each alone.
  acc.Add({0, -15, 0, 0.8, 0, 0.1}, tag++);
  acc.Add({0, 12, 0, -0.7, 0, 0.6}, tag++);
  acc.Add({0, 7, 0, 0.9, 0, -0.9}, tag++);
  // Parameters not voted on (rx) do not split cells.
  acc.Add({40, 3, 0, 0.25, 0, -0.4}, tag++);
  const PoseAccumulator::Peak p = acc.FindPeak();
  ASSERT_TRUE(p.valid);
  EXPECT_EQ(p.votes, 6);
  EXPECT_EQ(p.runner_up, 1);
  EXPECT_NEAR(p.mean[1], 3.0, 1e-9);
  EXPECT_NEAR(p.mean[3], 0.25, 1e-9);
  EXPECT_NEAR(p.mean[5], -0.4, 1e-9);
  EXPECT_DOUBLE_EQ(p.mean[0], 0.0);  // not a voted parameter
  EXPECT_EQ(p.tags.size(), 6u);
  EXPECT_TRUE(acc.HasClearPeak(6, 2.0));
  EXPECT_FALSE(acc.HasClearPeak(7, 2.0));
}

TEST(PoseAccumulator, NeighbourhoodSmoothingBeatsASingleCell) {
  PoseAccumulator acc({1, 3, 5}, {1, 1, 1, 1, 1, 1});
  // Three votes in one cell far away, versus four spread over adjacent cells.
  for (int i = 0; i < 3; ++i) acc.Add({0, 10.5, 0, 10.5, 0, 10.5}, i);
  acc.Add({0, 0.5, 0, 0.5, 0, 0.5}, 10);
  acc.Add({0, 1.5, 0, 0.5, 0, 0.5}, 11);
  acc.Add({0, 0.5, 0, 1.5, 0, 0.5}, 12);
  acc.Add({0, 0.5, 0, 0.5, 0, 1.5}, 13);
  const auto p = acc.FindPeak();
  EXPECT_EQ(p.votes, 4);
  EXPECT_EQ(p.runner_up, 3);
  EXPECT_LT(p.mean[1], 2.0);
  EXPECT_FALSE(acc.HasClearPeak(3, 2.0));  // 4 is not twice 3: no early stop
}

TEST(PoseAccumulator, SixDimensionsAndNonFiniteVotes) {
  PoseAccumulator acc({0, 1, 2, 3, 4, 5}, {2, 2, 2, 0.1, 0.1, 0.1});
  EXPECT_FALSE(acc.Add({NAN, 0, 0, 0, 0, 0}, 0));
  EXPECT_EQ(acc.votes(), 0);
  acc.Add({1, 1, 1, 0.01, 0.01, 0.01}, 1);
  acc.Add({1.2, 1, 1, 0.02, 0.01, 0.01}, 2);
  // Differs only in rz by many cells: not a neighbour in 6-D.
  acc.Add({1, 1, 30, 0.01, 0.01, 0.01}, 3);
  const auto p = acc.FindPeak();
  EXPECT_EQ(p.votes, 2);
  EXPECT_NEAR(p.mean[0], 1.1, 1e-9);
}

}  // namespace
}  // namespace ulysse
