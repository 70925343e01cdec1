#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/io/trajectory_eval.h"

namespace ulysse {
namespace {

StampedPose At(double t, const Rigid3& pose) { return {t, pose}; }

Rigid3 Pose(double yaw_deg, const Vector3& position) {
  return Rigid3(AxisAngle(Vector3::UnitY(), Deg2Rad(yaw_deg)), position);
}

TEST(CompareTrajectories, KnownErrorsAndStatistics) {
  std::vector<StampedPose> gt, est;
  // Ground truth every 0.1 s; the estimate is off by known amounts.
  const double t_err[] = {0.01, 0.02, 0.03, 0.10};  // metres
  const double r_err[] = {0.5, 0.25, 2.0, 0.1};     // degrees
  for (int i = 0; i < 4; ++i) {
    const Rigid3 g = Pose(10.0 * i, Vector3(i, 0, 2 * i));
    gt.push_back(At(0.1 * i, g));
    // Position moved along x; rotation about the camera's own y.
    est.push_back(At(0.1 * i + 0.0004,
                     Rigid3(g.rotation * Eigen::Quaterniond(AxisAngle(Vector3::UnitY(), Deg2Rad(r_err[i]))),
                            g.translation + Vector3(t_err[i], 0, 0))));
  }
  const TrajectoryErrors e = CompareTrajectories(est, gt, 0.05, 1.0, 1e-3);
  EXPECT_EQ(e.estimate_count, 4);
  EXPECT_EQ(e.groundtruth_count, 4);
  EXPECT_EQ(e.matched, 4);
  ASSERT_EQ(e.frames.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(e.frames[i].translation_m, t_err[i], 1e-12);
    EXPECT_NEAR(e.frames[i].rotation_deg, r_err[i], 1e-9);
    EXPECT_DOUBLE_EQ(e.frames[i].groundtruth_timestamp, 0.1 * i);
  }
  // Frame 0 and 1 pass; frame 2 fails on rotation, frame 3 on translation.
  EXPECT_TRUE(e.frames[0].success);
  EXPECT_TRUE(e.frames[1].success);
  EXPECT_FALSE(e.frames[2].success);
  EXPECT_FALSE(e.frames[3].success);
  EXPECT_EQ(e.success, 2);
  EXPECT_DOUBLE_EQ(e.success_rate, 0.5);
  EXPECT_NEAR(e.translation_m.mean, 0.04, 1e-12);
  EXPECT_NEAR(e.translation_m.median, 0.025, 1e-12);
  EXPECT_NEAR(e.translation_m.rms, std::sqrt((1e-4 + 4e-4 + 9e-4 + 1e-2) / 4), 1e-12);
  EXPECT_NEAR(e.translation_m.max, 0.10, 1e-12);
  EXPECT_NEAR(e.rotation_deg.mean, 2.85 / 4, 1e-9);
  EXPECT_NEAR(e.rotation_deg.median, (0.25 + 0.5) / 2, 1e-9);
  EXPECT_NEAR(e.rotation_deg.max, 2.0, 1e-9);
  EXPECT_THAT(e.Summary(), ::testing::HasSubstr("matched 4/4"));
  EXPECT_THAT(e.Summary(), ::testing::HasSubstr("success 2 (50.0%"));
}

TEST(CompareTrajectories, AssociatesNearestWithinTolerance) {
  std::vector<StampedPose> gt = {At(0.3, Pose(0, Vector3(3, 0, 0))), At(0.1, Pose(0, Vector3(1, 0, 0))),
                                 At(0.2, Pose(0, Vector3(2, 0, 0)))};  // unsorted on purpose
  std::vector<StampedPose> est = {
      At(0.1009, Pose(0, Vector3(1, 0, 0))),   // 0.9 ms from 0.1: matched
      At(0.1502, Pose(0, Vector3(2, 0, 0))),   // 50 ms from both: unmatched
      At(0.1995, Pose(0, Vector3(2, 0, 0))),   // nearest is 0.2
      At(0.45, Pose(0, Vector3(3, 0, 0))),     // beyond the end
      At(-1.0, Pose(0, Vector3(0, 0, 0)))};    // before the start
  const TrajectoryErrors e = CompareTrajectories(est, gt);
  EXPECT_EQ(e.matched, 2);
  ASSERT_EQ(e.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(e.frames[0].groundtruth_timestamp, 0.1);
  EXPECT_DOUBLE_EQ(e.frames[1].groundtruth_timestamp, 0.2);
  EXPECT_EQ(e.success, 2);
  EXPECT_DOUBLE_EQ(e.success_rate, 1.0);
  EXPECT_EQ(e.translation_m.max, 0);

  // A wider tolerance picks up the 0.15 estimate (nearest: 0.2 at 49.8 ms).
  const TrajectoryErrors wide = CompareTrajectories(est, gt, 0.05, 1.0, 0.06);
  EXPECT_EQ(wide.matched, 3);
  EXPECT_DOUBLE_EQ(wide.frames[1].groundtruth_timestamp, 0.2);
}

TEST(CompareTrajectories, NonFiniteEstimatesFailAndStayOutOfStats) {
  std::vector<StampedPose> gt = {At(0, Pose(0, Vector3::Zero())), At(1, Pose(0, Vector3::Zero()))};
  StampedPose bad = At(1, Rigid3());
  bad.pose.translation.x() = std::numeric_limits<double>::quiet_NaN();
  const TrajectoryErrors e = CompareTrajectories({At(0, Pose(0, Vector3(0.01, 0, 0))), bad}, gt);
  EXPECT_EQ(e.matched, 2);
  EXPECT_EQ(e.non_finite, 1);
  EXPECT_EQ(e.success, 1);
  EXPECT_DOUBLE_EQ(e.success_rate, 0.5);
  EXPECT_NEAR(e.translation_m.max, 0.01, 1e-15);
  EXPECT_FALSE(e.frames[1].success);
  EXPECT_TRUE(std::isinf(e.frames[1].translation_m));
}

TEST(CompareTrajectories, EmptyInputs) {
  const TrajectoryErrors e = CompareTrajectories({}, {At(0, Rigid3())});
  EXPECT_EQ(e.matched, 0);
  EXPECT_EQ(e.success_rate, 0);
  EXPECT_EQ(CompareTrajectories({At(0, Rigid3())}, {}).matched, 0);
}

}  // namespace
}  // namespace ulysse
