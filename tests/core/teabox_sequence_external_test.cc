// Loads the ViSP teabox Blender sequence from the shared data folder.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/sequence.h"
#include "core/io/trajectory_eval.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;

const fs::path kTeabox = fs::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";

TEST(TeaboxSequence, Loads) {
  if (!fs::exists(kTeabox / "sequence.yaml")) {
    GTEST_SKIP() << "shared data absent: " << kTeabox.string() << "/sequence.yaml not found";
  }
  const Sequence s = LoadSequence(kTeabox);
  EXPECT_EQ(s.frames.size(), 49u);
  EXPECT_EQ(s.camera.fx, 700);
  EXPECT_EQ(s.camera.fy, 700);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_FALSE(s.camera.HasDistortion());
  EXPECT_EQ(s.motion, MotionModel::kFree);
  EXPECT_EQ(s.model.vertices.size(), 8u);
  EXPECT_EQ(s.model.edges.size(), 12u);
  for (const FrameRef& f : s.frames) EXPECT_TRUE(fs::is_regular_file(f.path)) << f.path;

  ASSERT_EQ(s.groundtruth.size(), 49u);
  ASSERT_TRUE(s.initial_world_from_cam.has_value());
  const Rigid3& init = *s.initial_world_from_cam;
  const Rigid3& first = s.groundtruth.front().pose;
  EXPECT_EQ(s.groundtruth.front().timestamp, s.frames.front().timestamp);
  EXPECT_LT(PositionDistance(init, first), 1e-12);
  EXPECT_LT(RotationDistanceDeg(init, first), 1e-6);

  // Every frame has its ground-truth pose, so scoring the ground truth against
  // itself matches all 49 with zero error.
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  const TrajectoryErrors e = CompareTrajectories(s.groundtruth, s.groundtruth);
  EXPECT_EQ(e.matched, 49);
  EXPECT_EQ(e.success, 49);
  EXPECT_EQ(e.translation_m.max, 0);
}

}  // namespace
}  // namespace ulysse
