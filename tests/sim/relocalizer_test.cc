// Global localization (core/tracking/relocalizer.h) on frames rendered from
// the built-in sites.
#include <gtest/gtest.h>

#include <cmath>

#include "core/tracking/relocalizer.h"
#include "sim/planar_path.h"

namespace ulysse {
namespace {

using sim::CameraMount;
using sim::FloorPose;

TEST(CameraLevel, APoseIsItsLevelAtItsPositionAndHeading) {
  for (const double tilt : {-4.0, 0.0, 7.0}) {
    const CameraMount mount{1.3, tilt};
    const CameraLevel from_mount = LevelOfMount(sim::BaseFromCam(mount));
    EXPECT_NEAR(from_mount.height_m, 1.3, 1e-12);
    for (const double heading : {-170.0, -30.0, 0.0, 8.0, 95.0}) {
      const Rigid3 truth = sim::WorldFromCam(FloorPose{0.7, -2.1, heading}, mount);
      const CameraLevel from_pose = LevelOfPose(truth, Vector3::UnitY());
      EXPECT_NEAR(from_pose.height_m, 1.3, 1e-12);
      EXPECT_LT(from_pose.level_from_cam.angularDistance(from_mount.level_from_cam), 1e-9);
      const Rigid3 rebuilt = PoseFromLevel(from_mount, Vector3::UnitY(), Vector3(0.7, 5.0, -2.1), heading);
      EXPECT_LT(PositionDistance(rebuilt, truth), 1e-9) << "tilt " << tilt << " heading " << heading;
      EXPECT_LT(RotationDistanceDeg(rebuilt, truth), 1e-7) << "tilt " << tilt << " heading " << heading;
    }
  }
}

// The score of a pose: the image length it explains, discounted by the share
// of its visible model that the image does not show.
TEST(ExplanationScore, APoseThatPredictsEdgesTheImageLacksScoresLower) {
  // Exponent 0: the explained length alone.
  EXPECT_DOUBLE_EQ(ExplanationScore(1000, 4000, 0.0), 1000);
  // The same explained length, twice the visible model: lower by sqrt(2).
  EXPECT_NEAR(ExplanationScore(1000, 2000, 0.5) / ExplanationScore(1000, 4000, 0.5), std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(ExplanationScore(1000, 1000, 0.5), 1000);  // everything in view explained
  EXPECT_DOUBLE_EQ(ExplanationScore(1200, 1000, 0.5), 1200);  // support over the visible length: no bonus
  EXPECT_GT(ExplanationScore(1100, 4000, 0.5), ExplanationScore(1000, 4000, 0.5));
  EXPECT_EQ(ExplanationScore(0, 4000, 0.5), 0);
  EXPECT_EQ(ExplanationScore(1000, 0, 0.5), 0);  // nothing in view: no explanation
}

}  // namespace
}  // namespace ulysse
