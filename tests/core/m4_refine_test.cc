// M4 with the odometry's prior (M4RefineOptions::prior_noise_max_matches):
// a few lines fitted at 2-3 px are weighed against the prior as noisy as
// they are, so the pose stays nearer the prior; many lines are left alone.
#include "core/tracking/m4_refine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/estimators/synthetic_lines.h"
#include "core/scene/visibility.h"
#include "core/tracking/tracker_config.h"
#include "tests/support/two_boxes.h"

namespace ulysse {
namespace {

using testing::Pose;
using testing::TwoBoxes;

struct NoisyView {
  std::shared_ptr<SiteModel> model = TwoBoxes();
  Camera camera = DefaultSyntheticCamera();
  Rigid3 truth = Pose(0, 0, 0);
  FrameEvidence evidence;

  // The `count` longest visible edges as segments, each moved across itself
  // by +-`offset_px` (alternately), so no pose fits them under about that.
  NoisyView(size_t count, double offset_px) {
    std::vector<VisibleEdge> visible = VisibleEdges(*model, camera, truth.Inverse(), VisibilityOptions{});
    std::sort(visible.begin(), visible.end(), [](const VisibleEdge& a, const VisibleEdge& b) {
      return (a.p2 - a.p1).norm() > (b.p2 - b.p1).norm();
    });
    visible.resize(std::min(count, visible.size()));
    for (size_t i = 0; i < visible.size(); ++i) {
      const Vector2 along = (visible[i].p2 - visible[i].p1).normalized();
      const Vector2 across(-along.y(), along.x());
      const double shift = (i % 2 == 0 ? 1 : -1) * offset_px;
      Segment s;
      s.p1 = visible[i].p1 + shift * across;
      s.p2 = visible[i].p2 + shift * across;
      UpdateGeometry(&s);
      evidence.segments.push_back(s);
    }
    evidence.model = model.get();
    evidence.camera = &camera;
  }

  M4Outcome Refine(int prior_noise_max_matches) const {
    M4RefineOptions o = MakeM4RefineOptions(TrackerConfig(), /*init=*/true, /*planar=*/true, Vector3::UnitY());
    Matrix6 cov = Matrix6::Zero();
    cov.diagonal() << 0.02 * 0.02, 0.02 * 0.02, 0.02 * 0.02, std::pow(Deg2Rad(0.3), 2), std::pow(Deg2Rad(0.3), 2),
        std::pow(Deg2Rad(0.3), 2);
    o.m2.prior = PosePrior{truth, cov, 1.0};
    o.prior_noise_max_matches = prior_noise_max_matches;
    o.prior_max_pixel_sigma = 3.0;
    return RefineM4(evidence, truth, o);
  }
};

TEST(M4Refine, AFewNoisyLinesAreWeighedAgainstThePriorAsNoisyAsTheyFit) {
  const NoisyView view(6, 2.5);
  ASSERT_EQ(view.evidence.segments.size(), 6u);
  const M4Outcome plain = view.Refine(0);
  const M4Outcome weighed = view.Refine(8);
  ASSERT_TRUE(plain.valid) << plain.failure;
  ASSERT_TRUE(weighed.valid) << weighed.failure;
  EXPECT_GT(plain.summary.mean_error_px, 1.0) << "the lines fit worse than the prior's 1 px";
  const double plain_off = PositionDistance(plain.cam_from_world.Inverse(), view.truth);
  const double weighed_off = PositionDistance(weighed.cam_from_world.Inverse(), view.truth);
  EXPECT_GT(plain_off, 0.002) << "the noisy lines pull the pose off the prior";
  EXPECT_LT(weighed_off, 0.8 * plain_off) << "plain " << plain_off << " m, weighed " << weighed_off << " m";
  EXPECT_EQ(weighed.matches.size(), plain.matches.size());
}

TEST(M4Refine, ManyLinesOrAPoorFitUnderThePriorsNoiseAreLeftAlone) {
  {
    const NoisyView view(12, 2.5);  // as many as prior_noise_max_matches or more: not weighed again
    ASSERT_GE(view.evidence.segments.size(), 8u);
    const M4Outcome plain = view.Refine(0);
    const M4Outcome weighed = view.Refine(8);
    ASSERT_TRUE(plain.valid && weighed.valid);
    ASSERT_GE(plain.matches.size(), 8u);
    EXPECT_TRUE(weighed.cam_from_world.translation.isApprox(plain.cam_from_world.translation, 1e-12));
  }
  {
    const NoisyView view(6, 0.3);  // fits under the prior's 1 px: not weighed again
    const M4Outcome plain = view.Refine(0);
    const M4Outcome weighed = view.Refine(8);
    ASSERT_TRUE(plain.valid && weighed.valid);
    EXPECT_LT(plain.summary.mean_error_px, 1.0);
    EXPECT_TRUE(weighed.cam_from_world.translation.isApprox(plain.cam_from_world.translation, 1e-12));
  }
}

}  // namespace
}  // namespace ulysse
