// Stripes painted just inside the model's faces (sim --stripes): the tracker
// matches the faces' borders, not the paint (issue 10, section 1).
#include <gtest/gtest.h>

#include <string>

#include "core/tracking/m3_matching.h"
#include "tests/support/simulated_run.h"

namespace ulysse {
namespace {

using testing::SimulatedRun;

struct MatchCount {
  int matched = 0;
  int off_border = 0;  // further than 2.5 px from the edge's true projection
  double error_m = 0;  // summed position errors
};

// Each frame tracked from its true pose moved by a few centimetres (a
// prediction's error), so that the paint lies as near as the borders.
MatchCount TrackFromNearby(const SimulatedRun& run, const TrackerConfig& config) {
  const SiteModel& model = run.sequence().model;
  const Camera& camera = run.sequence().camera;
  MatchCount count;
  for (size_t i = 0; i < run.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const double a = 1.5707963 * k + 0.4;
      const Rigid3 shift(Eigen::Quaterniond(Eigen::AngleAxisd(0.008 * (k % 2 ? 1 : -1), Vector3::UnitY())),
                         Vector3(0.04 * std::cos(a), 0.01 * (k - 1.5), 0.04 * std::sin(a)));
      auto localizer = run.MakeLocalizer(config);
      localizer->Reset(run.Truth(i) * shift);
      const StepResult r = localizer->Step(run.Image(i), Odometry::None(), run.sequence().frames[i].timestamp);
      count.error_m += PositionDistance(r.world_from_cam, run.Truth(i));
      const Rigid3 cam_from_world = run.Truth(i).Inverse();
      for (const MatchedEdge& m : r.matched) {
        const ModelEdge& e = model.edges[m.edge_id];
        const Vector3 p = cam_from_world * model.vertices[e.v1], q = cam_from_world * model.vertices[e.v2];
        if (p.z() <= 0.05 || q.z() <= 0.05) continue;
        const Vector2 pa = camera.ProjectIdeal(p), pb = camera.ProjectIdeal(q);
        const double d = 0.5 * (PointLineDistance(m.segment.p1, pa, pb) + PointLineDistance(m.segment.p2, pa, pb));
        ++count.matched;
        if (d > 2.5) ++count.off_border;
      }
    }
  }
  return count;
}

TEST(FaceBorderOnSites, StripesInsideTheFacesAreNotMatchedForTheirBorders) {
  sim::RunOptions options;
  options.frames = 10;
  options.step_m = 0.4;
  options.seed = 23;
  options.stripes.inset_m = 0.03;
  const SimulatedRun run("airlock", options);
  ASSERT_GT(run.summary().stripes, 100);
  const MatchCount judged = TrackFromNearby(run, TrackerConfig{});
  TrackerConfig blind;
  blind.face_border.enabled = false;
  const MatchCount plain = TrackFromNearby(run, blind);
  SCOPED_TRACE("face_border on: " + std::to_string(judged.off_border) + " of " + std::to_string(judged.matched) +
               " matches off the border, error " + std::to_string(judged.error_m) + " m; off: " +
               std::to_string(plain.off_border) + " of " + std::to_string(plain.matched) + ", " +
               std::to_string(plain.error_m) + " m");
  ASSERT_GT(plain.matched, 200);
  // Without the test the paint is taken for borders often (seeds 23, 31, 47:
  // 16-25 % of the matches with a free first M2, 9.7 % on seed 23 since the
  // planar start keeps the mount's height); with it a half to a third as
  // often, the poses are nearer the truth, and about as many edges match.
  EXPECT_GT(plain.off_border, plain.matched / 20);
  EXPECT_LT(judged.off_border * 4, plain.off_border * 3);
  EXPECT_LT(judged.error_m, plain.error_m);
  EXPECT_GT(judged.matched * 10, plain.matched * 9);
}

}  // namespace
}  // namespace ulysse
