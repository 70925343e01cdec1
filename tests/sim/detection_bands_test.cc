// Detection in bands around the predicted edges (issue 12 §2) on simulated
// airlock runs: the segments near the model's edges are the full image's,
// the whole image comes back after LOST, on a reset and when switched off,
// and the track with bands is the track without them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/features/detection_scratch.h"
#include "core/features/frame_segments.h"
#include "core/scene/visibility.h"
#include "core/tracking/detection_bands.h"
#include "tests/support/simulated_run.h"

namespace ulysse {
namespace {

using testing::SimulatedRun;

sim::RunOptions Options(int frames, std::uint64_t seed) {
  sim::RunOptions o;
  o.frames = frames;
  o.odometry_scale = 0.75;
  o.seed = seed;
  return o;
}

double PointLine(const Vector2& p, const Vector2& a, const Vector2& b) {
  const Vector2 d = (b - a).normalized();
  const Vector2 q = p - a;
  return std::abs(d.x() * q.y() - d.y() * q.x());
}

// Both ends within `px` of the piece's line and their middle over the piece.
bool Along(const Segment& s, const VisibleEdge& e, double px) {
  const Vector2 d = (e.p2 - e.p1).normalized();
  const double t = (0.5 * (s.p1 + s.p2) - e.p1).dot(d);
  return PointLine(s.p1, e.p1, e.p2) <= px && PointLine(s.p2, e.p1, e.p2) <= px && t >= 0 &&
         t <= (e.p2 - e.p1).norm();
}

// The same endpoints (either order: a chain is walked from its first pixel
// in raster order, which a cut can change) and gradient.
bool SameSegment(const Segment& a, const Segment& b) {
  const bool ends = ((a.p1 - b.p1).norm() < 1e-9 && (a.p2 - b.p2).norm() < 1e-9) ||
                    ((a.p1 - b.p2).norm() < 1e-9 && (a.p2 - b.p1).norm() < 1e-9);
  return ends && std::abs(a.gradient_magnitude - b.gradient_magnitude) < 1e-9 &&
         std::abs(std::remainder(a.gradient_angle - b.gradient_angle, 2 * M_PI)) < 1e-9;
}

// `part` lies on `whole` (within a pixel of its line, inside its extent) and
// covers most of it.
bool PartOf(const Segment& part, const Segment& whole) {
  const Vector2 d = (whole.p2 - whole.p1).normalized();
  auto inside = [&](const Vector2& p) {
    const double t = (p - whole.p1).dot(d);
    return PointLine(p, whole.p1, whole.p2) <= 1.0 && t >= -1.0 && t <= whole.length + 1.0;
  };
  return inside(part.p1) && inside(part.p2) && part.length >= 0.75 * whole.length;
}

TEST(DetectionBands, SegmentsAlongTheVisibleEdgesAreTheWholeImagesOrTheirParts) {
  const SimulatedRun run("airlock", Options(6, 11));
  ASSERT_EQ(run.size(), 6u);
  const Sequence& seq = run.sequence();
  std::string error;
  const auto detector = MakeDetector(TrackerConfig{}.detector, &error);
  ASSERT_TRUE(detector) << error;
  ASSERT_TRUE(detector->SupportsMask());
  const TrackerConfig config;
  // A prediction a centimetre and a tenth of a degree uncertain.
  Matrix6 covariance = Matrix6::Zero();
  covariance.diagonal() << 1e-4, 1e-4, 1e-4, 3e-6, 3e-6, 3e-6;
  DetectionScratch scratch;
  DetectionMask mask;
  int compared = 0, same = 0, part = 0;
  for (size_t i = 0; i < run.size(); ++i) {
    const cv::Mat gray = run.Image(i);
    const std::vector<VisibleEdge> visible = VisibleEdges(seq.model, seq.camera, run.Truth(i).Inverse());
    const DetectionBands bands = MarkDetectionBands(visible, seq.camera, run.Truth(i), covariance,
                                                    config.m4.max_distance_px, IntegrityFigures::kNaN, config.bands,
                                                    &mask);
    EXPECT_GT(bands.coverage, 0.05);
    EXPECT_LT(bands.coverage, 0.9);
    EXPECT_GE(bands.max_half_width_px, config.bands.min_half_width_px);
    std::vector<Segment> full, banded;
    DetectFrameSegments(*detector, seq.camera, gray, &scratch, &full);
    DetectFrameSegments(*detector, seq.camera, gray, &scratch, &banded, &mask);
    EXPECT_LT(banded.size(), full.size());
    // What M4 would match: the full image's segments lying along a visible
    // edge (within its fine matching distance).
    for (const Segment& s : full) {
      if (s.length < config.m4.min_length_px) continue;
      const bool along = std::any_of(visible.begin(), visible.end(), [&](const VisibleEdge& e) {
        return (e.p2 - e.p1).norm() >= config.m4.min_length_px && Along(s, e, config.m4.max_distance_px);
      });
      if (!along) continue;
      ++compared;
      if (std::any_of(banded.begin(), banded.end(), [&](const Segment& b) { return SameSegment(s, b); })) {
        ++same;
      } else if (std::any_of(banded.begin(), banded.end(), [&](const Segment& b) { return PartOf(b, s); })) {
        ++part;
      }
    }
  }
  ASSERT_GT(compared, 60);
  std::printf("%d segments along the visible edges: %d the same, %d a part of the full image's\n", compared, same,
              part);
  // Every one is found: the same segment, bit for bit, when its chain of edge
  // pixels lies in the bands; a part of it when the chain goes on outside
  // (past the edge's end into clutter), then cut at the band's border.
  EXPECT_EQ(same + part, compared);
  EXPECT_GE(same, 0.85 * compared);
}

TEST(DetectionBands, TheWholeImageAfterLostOnResetAndWhenSwitchedOff) {
  const SimulatedRun run("airlock", Options(12, 12));
  ASSERT_EQ(run.size(), 12u);
  const auto localizer = run.MakeLocalizer();
  localizer->Reset(*run.sequence().initial_world_from_cam);
  std::vector<StepResult> results;
  for (size_t i = 0; i < 6; ++i) results.push_back(localizer->Step(run.Image(i), run.OdometryOf(i)));
  EXPECT_EQ(results[0].path, "init");
  EXPECT_EQ(results[0].detection_coverage, 1.0);  // a reset: no prediction to trust
  int banded = 0;
  for (size_t i = 1; i < results.size(); ++i) {
    ASSERT_NE(results[i].status, TrackStatus::kLost) << i << ": " << results[i].reason;
    banded += results[i].detection_coverage < 1.0;
  }
  EXPECT_GE(banded, 3) << "the steady frames search bands only";
  // A blank frame: LOST; the next frame searches the whole image.
  const cv::Mat blank(run.sequence().camera.height, run.sequence().camera.width, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(localizer->Step(blank, run.OdometryOf(6)).status, TrackStatus::kLost);
  EXPECT_TRUE(std::isnan(localizer->state().prediction_error_px));
  const StepResult after = localizer->Step(run.Image(7), run.OdometryOf(7));
  EXPECT_EQ(after.detection_coverage, 1.0) << after.path;

  TrackerConfig off;
  off.bands.enabled = false;
  const auto full = run.MakeLocalizer(off);
  full->Reset(*run.sequence().initial_world_from_cam);
  for (size_t i = 0; i < run.size(); ++i) {
    EXPECT_EQ(full->Step(run.Image(i), run.OdometryOf(i)).detection_coverage, 1.0) << i;
  }
}

TEST(DetectionBands, TrackingWithBandsIsTrackingWithout) {
  const SimulatedRun run("airlock", Options(40, 13));
  ASSERT_EQ(run.size(), 40u);
  TrackerConfig off;
  off.bands.enabled = false;
  const auto with = run.MakeLocalizer();
  const auto without = run.MakeLocalizer(off);
  with->Reset(*run.sequence().initial_world_from_cam);
  without->Reset(*run.sequence().initial_world_from_cam);
  int banded = 0, right_with = 0, right_without = 0, ok_with = 0, ok_without = 0;
  double coverage = 0;
  for (size_t i = 0; i < run.size(); ++i) {
    const cv::Mat image = run.Image(i);
    const StepResult a = with->Step(image, run.OdometryOf(i));
    const StepResult b = without->Step(image, run.OdometryOf(i));
    banded += a.detection_coverage < 1.0;
    coverage += a.detection_coverage;
    right_with += a.status != TrackStatus::kLost && run.Right(a.world_from_cam, i);
    right_without += b.status != TrackStatus::kLost && run.Right(b.world_from_cam, i);
    ok_with += a.status == TrackStatus::kOk;
    ok_without += b.status == TrackStatus::kOk;
    if (a.status != TrackStatus::kLost && b.status != TrackStatus::kLost) {
      EXPECT_LT(PositionDistance(a.world_from_cam, b.world_from_cam), 0.005) << "frame " << i;
      EXPECT_LT(RotationDistanceDeg(a.world_from_cam, b.world_from_cam), 0.1) << "frame " << i;
    }
    if (a.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(a.world_from_cam, i)) << "a wrong OK at frame " << i;
    }
  }
  std::printf("bands: %d of %zu frames, mean share of the image searched %.2f; right %d vs %d without, OK %d vs %d\n",
              banded, run.size(), coverage / run.size(), right_with, right_without, ok_with, ok_without);
  EXPECT_GE(banded, 30);
  EXPECT_GE(right_with, right_without);
  EXPECT_GE(ok_with, ok_without - 1);
}

}  // namespace
}  // namespace ulysse
