// Done-when check of the initial pose on frame 1 of ../shared/data/teabox-blender,
// by the same procedure as `ulysse project --correspondences-out --noise 0.5`
// then `ulysse init-pose`: the visible box edges as correspondences, segments
// = their ground-truth projections with 0.5 px Gaussian noise on each endpoint
// coordinate. Bounds: 9 edges within 2 mm and 0.3 deg of the ground truth, 4
// edges within 5 mm and 1 deg. The error is noise-limited (the least-squares
// pose itself moves by about that much from one noise draw to the next), so
// the bounds are asserted on the median over 20 seeds (the count of seeds
// within them is printed); every seed must reach the least-squares optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/base/statistics.h"
#include "core/estimators/correspondence_matches.h"
#include "core/estimators/initial_pose.h"
#include "core/io/sequence.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;

struct Errors {
  double position_mm = 0, rotation_deg = 0, object_mm = 0;
};

void CheckEdges(int num_edges, double max_mm, double max_deg) {
  const fs::path dir = fs::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";
  if (!fs::exists(dir / "sequence.yaml")) GTEST_SKIP() << "no " << dir << ": external data absent";
  const Sequence seq = LoadSequence(dir);
  const Rigid3 truth = seq.groundtruth.at(0).pose;  // world_from_cam of frame 1
  std::vector<double> mm, deg;
  int within = 0;
  const int kSeeds = 20;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const std::vector<Correspondence> corr =
        CorrespondencesAtPose(seq.model, seq.camera, truth.Inverse(), num_edges, 0.5, seed);
    ASSERT_EQ(int(corr.size()), num_edges);
    const std::vector<LineMatch> matches = MatchesFromCorrespondences(seq.model, seq.camera, corr);
    const InitialPoseResult r = EstimateInitialPose(matches, seq.camera);
    ASSERT_TRUE(r.ok) << r.message;
    // The search must find the least-squares pose (M2 started at the truth).
    const LinePoseSummary optimum = EstimateLinePose(matches, seq.camera, truth.Inverse());
    EXPECT_LT(RotationDistanceDeg(r.refined.cam_from_world, optimum.cam_from_world), 1e-4);
    const Rigid3 estimate = r.refined.cam_from_world.Inverse();
    Errors e;
    e.position_mm = 1000 * PositionDistance(estimate, truth);
    e.rotation_deg = RotationDistanceDeg(estimate, truth);
    e.object_mm = 1000 * (r.refined.cam_from_world.translation - truth.Inverse().translation).norm();
    std::printf("%d edges, seed %2u: camera position %.3f mm, rotation %.4f deg, box in camera %.3f mm\n",
                num_edges, seed, e.position_mm, e.rotation_deg, e.object_mm);
    within += e.position_mm < max_mm && e.rotation_deg < max_deg;
    mm.push_back(e.position_mm);
    deg.push_back(e.rotation_deg);
  }
  std::printf("%d edges: %d of %d seeds within %.1f mm and %.2f deg; median %.3f mm, %.4f deg\n",
              num_edges, within, kSeeds, max_mm, max_deg, Median(mm), Median(deg));
  EXPECT_LT(Median(mm), max_mm);
  EXPECT_LT(Median(deg), max_deg);
}

TEST(InitialPoseTeabox, NineVisibleEdges) { CheckEdges(9, 2.0, 0.3); }
TEST(InitialPoseTeabox, FourOfTheEdges) { CheckEdges(4, 5.0, 1.0); }

}  // namespace
}  // namespace ulysse
