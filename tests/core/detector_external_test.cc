// The default segment detector on the real teabox-blender frames: most of the
// visible box edges, projected with the ground truth, are recovered.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "core/features/detector.h"
#include "core/features/segment_coverage.h"
#include "core/io/sequence.h"
#include "core/scene/visibility.h"

namespace ulysse {
namespace {

const std::filesystem::path kTeabox = std::filesystem::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";

TEST(DefaultDetectorOnTeabox, RecoversMostVisibleBoxEdgesOfFrameOne) {
  if (!std::filesystem::exists(kTeabox / "sequence.yaml"))
    GTEST_SKIP() << "external data absent: " << kTeabox << " (see ../shared/data/README.md)";
  const Sequence seq = LoadSequence(kTeabox);
  ASSERT_FALSE(seq.frames.empty());
  ASSERT_FALSE(seq.groundtruth.empty());
  ASSERT_NEAR(seq.groundtruth.front().timestamp, seq.frames.front().timestamp, 1e-6);
  const cv::Mat gray = cv::imread(seq.frames.front().path.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(gray.empty()) << seq.frames.front().path;

  std::string error;
  auto detector = MakeDetector(DetectorOptions{}, &error);
  ASSERT_TRUE(detector) << error;
  const auto segments = detector->Detect(gray);
  const auto visible = VisibleEdges(seq.model, seq.camera, seq.groundtruth.front().pose.Inverse());
  // Three faces of the box face the camera: 9 edges.
  ASSERT_EQ(visible.size(), 9u);

  int recovered = 0;
  for (const auto& e : visible) {
    if (CoveredFraction(e.p1, e.p2, segments) < 0.5) continue;
    ++recovered;
    // The segments on a box edge measure a gradient across it.
    const Vector2 d = (e.p2 - e.p1).normalized();
    for (const auto& s : segments) {
      if (CoveredFraction(e.p1, e.p2, {s}) < 0.2) continue;
      const Vector2 g(std::cos(s.gradient_angle), std::sin(s.gradient_angle));
      EXPECT_LT(std::abs(g.dot(d)), std::sin(Deg2Rad(25))) << "edge " << e.edge_id;
      EXPECT_GT(s.gradient_magnitude, 2.0) << "edge " << e.edge_id;
    }
  }
  // Measured with the default options (chain): 7 of 9 on frame 1 (69 segments).
  // The misses: an edge between two bright faces, one seen at a grazing angle,
  // with almost no contrast, and a low-contrast bottom edge. One of margin.
  EXPECT_GE(recovered, 6) << segments.size() << " segments";
  // A textured box gives clutter, but not an explosion of segments.
  EXPECT_GT(segments.size(), 9u);
  EXPECT_LT(segments.size(), 400u);
}

}  // namespace
}  // namespace ulysse
