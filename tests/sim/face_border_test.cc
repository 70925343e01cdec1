// Stripes painted just inside the model's faces (sim --stripes): the tracker
// matches the faces' borders, not the paint (issue 10, section 1).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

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
// prediction's error), so that the paint lies as near as the borders: four
// starts a frame, each step handed to visit(frame index, start, result).
template <typename Visit>
void StepFromNearbyStarts(const SimulatedRun& run, const TrackerConfig& config, Visit visit) {
  for (size_t i = 0; i < run.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const double a = 1.5707963 * k + 0.4;
      const Rigid3 shift(Eigen::Quaterniond(Eigen::AngleAxisd(0.008 * (k % 2 ? 1 : -1), Vector3::UnitY())),
                         Vector3(0.04 * std::cos(a), 0.01 * (k - 1.5), 0.04 * std::sin(a)));
      auto localizer = run.MakeLocalizer(config);
      localizer->Reset(run.Truth(i) * shift);
      visit(i, k, localizer->Step(run.Image(i), Odometry::None(), run.sequence().frames[i].timestamp));
    }
  }
}

MatchCount TrackFromNearby(const SimulatedRun& run, const TrackerConfig& config) {
  const SiteModel& model = run.sequence().model;
  const Camera& camera = run.sequence().camera;
  MatchCount count;
  StepFromNearbyStarts(run, config, [&](size_t i, int, const StepResult& r) {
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
  });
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

// A pose fitted partly to lines that a parallel line beside could stand for
// (a border and its paint) is OK only if it stays put without them: frames
// whose pose moves more than the bound are not OK, and fewer wrong poses are
// reported OK than without the check. The check must hold where the band
// rule misses a stripe (its far side unseen), so it is judged here with that
// rule off; with it on (the default) this run has no wrong OK pose even
// without the check.
TEST(FaceBorderOnSites, APoseThatRestsOnParallelLineChoicesIsNotOk) {
  sim::RunOptions options;
  options.frames = 10;
  options.step_m = 0.4;
  options.seed = 47;  // 24 OK poses of 40 starts, 5 of them wrong without the checks
  options.stripes.inset_m = 0.03;
  const SimulatedRun run("airlock", options);
  struct Count {
    int ok = 0, wrong_ok = 0, checked = 0, refused = 0, left_out = 0;
  };
  auto track = [&](const TrackerConfig& config) {
    Count c;
    StepFromNearbyStarts(run, config, [&](size_t i, int k, const StepResult& r) {
      const IntegrityFigures& f = r.integrity;
      SCOPED_TRACE("frame " + std::to_string(i + 1) + " start " + std::to_string(k) + ": " + r.reason);
      if (std::isfinite(f.twin_shift_m)) {
        ++c.checked;
        EXPECT_GT(f.twin_matches, 0);
        const bool moved = f.twin_shift_m > config.integrity.max_twin_shift_m ||
                           f.twin_shift_deg > config.integrity.max_twin_shift_deg;
        if (moved) {
          ++c.refused;
          EXPECT_NE(r.status, TrackStatus::kOk);
          EXPECT_NE(r.reason.find("parallel line beside"), std::string::npos);
        }
      }
      // The same bound without each of the longest lines in turn.
      if (std::isfinite(f.leave_out_shift_m)) {
        ++c.left_out;
        if (f.leave_out_shift_m > config.integrity.max_twin_shift_m ||
            f.leave_out_shift_deg > config.integrity.max_twin_shift_deg) {
          EXPECT_NE(r.status, TrackStatus::kOk);
          EXPECT_NE(r.reason.find("longest lines"), std::string::npos);
        }
      }
      if (r.status == TrackStatus::kOk) {
        ++c.ok;
        if (!run.Right(r.world_from_cam, i)) ++c.wrong_ok;
      }
    });
    return c;
  };
  TrackerConfig defaults;
  defaults.integrity.max_twin_shift_m = 0;
  EXPECT_EQ(track(defaults).wrong_ok, 0) << "the band rule alone";
  TrackerConfig config;
  config.face_border.refuse_bands = false;
  const Count with = track(config);
  config.integrity.max_twin_shift_m = 0;
  const Count without = track(config);
  SCOPED_TRACE("with the check: " + std::to_string(with.wrong_ok) + " wrong of " + std::to_string(with.ok) +
               " OK, " + std::to_string(with.refused) + " of " + std::to_string(with.checked) +
               " checked refused; without: " + std::to_string(without.wrong_ok) + " wrong of " +
               std::to_string(without.ok) + " OK");
  EXPECT_EQ(without.checked, 0);
  EXPECT_EQ(without.left_out, 0);
  EXPECT_GT(with.left_out, 10);
  EXPECT_GE(with.checked, 5);
  EXPECT_GT(with.refused, 0);
  EXPECT_GT(without.wrong_ok, 0);
  EXPECT_LT(with.wrong_ok, without.wrong_ok);
  EXPECT_GT(with.ok * 2, without.ok) << "the check refused most poses";
}

// A stripe near the camera is wider: on airlock-550 with paint (a generated
// site kept as a fixture), 0.9 m from a panel the stripe's two sides are 15 px
// apart, and the panel's border, as grey as the panel beside it, is not seen.
// The panel's edge entering the view at frame 17 is matched to the stripe's
// far side. With the parallel-line limit at 12 px (the default before) neither
// the band rule nor the twin check saw the stripe's other side, and frame 19
// was OK 4.7 cm and 1.0 deg off; with the default no wrong pose is OK. The
// third passing frame OK needs after a pose that rested on its doubtful
// matches (integrity.confirm_after_separation) holds that frame back too, so
// the scenario needs both off.
TEST(FaceBorderOnSites, AStripeWideNearTheCameraIsNoBorderEither) {
  sim::RunOptions options;
  options.frames = 24;
  options.seed = 1083;
  options.odometry_scale = 0.75;
  options.stripes.inset_m = 0.03;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/airlock-550", options);
  ASSERT_GT(run.summary().stripes, 100);
  for (const auto& [max_gap_px, third_pass] :
       {std::pair{FaceBorderOptions{}.max_gap_px, true}, std::pair{12.0, true}, std::pair{12.0, false}}) {
    SCOPED_TRACE("max_gap_px " + std::to_string(max_gap_px) + (third_pass ? "" : ", two passing frames enough"));
    TrackerConfig config;
    config.face_border.max_gap_px = max_gap_px;
    config.integrity.confirm_after_separation = third_pass;
    int ok = 0, wrong_ok = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      if (r.status != TrackStatus::kOk) return;
      ++ok;
      if (!run.Right(r.world_from_cam, i)) ++wrong_ok;
    });
    EXPECT_GE(ok, 10);
    if (max_gap_px > 12 || third_pass) {
      EXPECT_EQ(wrong_ok, 0);
    } else {
      EXPECT_GE(wrong_ok, 1) << "the fixture no longer needs the wider limit";
    }
  }
}

// The generated airlock-610 (a fixture) with stripes, odometry at 75 %: from
// frame 9 the view thins to 4-9 model edges, their borders as grey as the
// wall and the stripes beside them seen. A stripe's side matched while the
// pose was in doubt was held by the gradient test to its own polarity, frame
// after frame: 4 matches, two of them stripes, the pose 7 cm and 1.4 deg off
// from frame 21 to 34 (DEGRADED: the checks held), 21 of the first 40 frames
// right. Such a match is no longer spared the band test
// (face_border.spare_doubtful_matches), and 36 are.
TEST(FaceBorderOnSites, AStripeMatchedWhileThePoseWasInDoubtIsNotHeld) {
  sim::RunOptions options;
  options.frames = 40;
  options.seed = 1083;
  options.odometry_scale = 0.75;
  options.stripes.inset_m = 0.03;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/airlock-610", options);
  ASSERT_GT(run.summary().stripes, 100);
  const int now = run.RightFrames(TrackerConfig{});
  TrackerConfig before;
  before.face_border.spare_doubtful_matches = true;
  const int held = run.RightFrames(before);
  SCOPED_TRACE("right frames of 40: " + std::to_string(now) + ", sparing doubtful matches " + std::to_string(held));
  EXPECT_GE(now, 34) << "right frames of 40";
  EXPECT_LE(held, 25) << "the fixture no longer shows the case";
}

}  // namespace
}  // namespace ulysse
