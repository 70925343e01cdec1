// What OK means (issue 10): the tracker's integrity checks and its recovery,
// on runs rendered from the built-in sites.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include "core/scene/model_loader.h"
#include "core/scene/structure_symmetry.h"
#include "core/tracking/integrity_text.h"
#include "tests/support/simulated_run.h"

namespace ulysse {
namespace {

using testing::Describe;
using testing::SimulatedRun;

// Odometry that claims a motion the images contradict: the frame is not OK,
// the reason says so, and the track goes on once the odometry agrees again.
TEST(IntegrityGate, OdometryThatContradictsTheImageIsNeverOk) {
  sim::RunOptions options;
  options.frames = 14;
  options.seed = 11;
  const SimulatedRun run("airlock", options);
  auto localizer = run.MakeLocalizer();
  localizer->Reset(run.sequence().initial_world_from_cam.value());
  // Frame 8's odometry puts the robot 0.3 m to the side of where it drives
  // (close enough for M4 to find the image's pose from the prediction).
  const Rigid3 side(Eigen::Quaterniond::Identity(), Vector3(0.3, 0, 0));
  int not_ok_after_jump = 0;
  for (size_t i = 0; i < run.size(); ++i) {
    Odometry odometry = run.OdometryOf(i);
    ASSERT_EQ(odometry.kind, Odometry::Kind::kAbsolute);
    if (i == 7) odometry.pose = side * odometry.pose;
    const StepResult r = localizer->Step(run.Image(i), odometry, run.sequence().frames[i].timestamp);
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
    }
    if (i < 7) {
      EXPECT_EQ(r.status, TrackStatus::kOk);
      // The covariance is the one the sigma is of.
      const Eigen::SelfAdjointEigenSolver<Matrix3> position(r.covariance.block<3, 3>(0, 0));
      EXPECT_NEAR(std::sqrt(position.eigenvalues().maxCoeff()), r.integrity.position_sigma_m, 1e-6);
    }
    if (i == 7) {
      EXPECT_NE(r.status, TrackStatus::kOk);
      EXPECT_NE(r.reason.find("inconsistent with the odometry"), std::string::npos);
      EXPECT_GT(r.integrity.innovation_sigma, r.integrity.innovation_gate);
      EXPECT_FALSE(r.integrity.fused);
      EXPECT_NE(IntegrityText(r.integrity).find("refused"), std::string::npos);
      // The image's pose is reported; the belief lies 0.3 m from it, and
      // the sigma says so (the image's own is under a centimetre).
      EXPECT_LT(r.integrity.image_position_sigma_m, 0.02);
      EXPECT_GT(r.integrity.position_sigma_m, 0.2);
      EXPECT_LT(PositionDistance(r.world_from_cam, run.Truth(i)), 3 * r.integrity.position_sigma_m);
      const Eigen::SelfAdjointEigenSolver<Matrix3> position(r.covariance.block<3, 3>(0, 0));
      const double sigma_of_covariance = std::sqrt(position.eigenvalues().maxCoeff());
      EXPECT_NEAR(sigma_of_covariance, r.integrity.position_sigma_m, 0.02) << "the covariance says the same";
    }
    if (i > 7 && r.status != TrackStatus::kOk) ++not_ok_after_jump;
    if (i == run.size() - 1) {
      EXPECT_EQ(r.status, TrackStatus::kOk) << "the track did not recover";
    }
  }
  // Frame 9's odometry step (back from the side) is just as wrong.
  EXPECT_LE(not_ok_after_jump, 3);
}

// A given first pose counts as one of the two passing frames OK needs only
// when the first image agrees with it within its sigma (reset_*_sigma):
// given 8 cm off, the first frame is right but not OK, the second is OK.
TEST(IntegrityGate, AGivenPoseTheImageMovesFarIsConfirmedBeforeOk) {
  sim::RunOptions options;
  options.frames = 3;
  options.seed = 13;
  const SimulatedRun run("airlock", options);
  const Rigid3 truth = run.sequence().initial_world_from_cam.value();
  const TrackerConfig config;
  for (const double offset_m : {0.01, 0.08}) {
    SCOPED_TRACE("given pose " + std::to_string(offset_m) + " m off");
    auto localizer = run.MakeLocalizer(config);
    localizer->Reset(Rigid3(truth.rotation, truth.translation + Vector3(offset_m, 0, 0)));
    const StepResult first = localizer->Step(run.Image(0), run.OdometryOf(0), run.sequence().frames[0].timestamp);
    SCOPED_TRACE(Describe(first, 0));
    ASSERT_NE(first.status, TrackStatus::kLost);
    EXPECT_TRUE(run.Right(first.world_from_cam, 0)) << "M4 did not pull the pose back to the image's";
    const bool far = offset_m > config.integrity.reset_position_sigma_m;
    EXPECT_EQ(first.status, far ? TrackStatus::kDegraded : TrackStatus::kOk);
    EXPECT_EQ(first.reason.find("confirming: the image moves the given pose") != std::string::npos, far);
    const StepResult second = localizer->Step(run.Image(1), run.OdometryOf(1), run.sequence().frames[1].timestamp);
    SCOPED_TRACE(Describe(second, 1));
    EXPECT_EQ(second.status, TrackStatus::kOk);
    EXPECT_TRUE(run.Right(second.world_from_cam, 1));
  }
}

// While LOST the result is the last trusted pose with its age, never an
// extrapolation; the track comes back when the images do.
TEST(IntegrityGate, LostReportsTheLastTrustedPoseAndItsAge) {
  sim::RunOptions options;
  options.frames = 12;
  options.seed = 12;
  const SimulatedRun run("airlock", options);
  TrackerConfig config;
  config.relocalization.mode = "off";  // the images come back: no global search needed
  auto localizer = run.MakeLocalizer(config);
  localizer->Reset(run.sequence().initial_world_from_cam.value());
  Rigid3 trusted;
  for (size_t i = 0; i < run.size(); ++i) {
    const bool blind = i >= 5 && i < 9;  // a covered lens: a black image
    const cv::Mat image = blind ? cv::Mat::zeros(run.Image(i).size(), CV_8UC1) : run.Image(i);
    const double t = run.sequence().frames[i].timestamp;
    const StepResult r = localizer->Step(image, run.OdometryOf(i), t);
    SCOPED_TRACE(Describe(r, i));
    if (!blind) {
      EXPECT_NE(r.status, TrackStatus::kLost);
      if (r.status == TrackStatus::kOk) trusted = r.world_from_cam;
      EXPECT_TRUE(run.Right(r.world_from_cam, i));
      continue;
    }
    ASSERT_EQ(r.status, TrackStatus::kLost);
    ASSERT_TRUE(r.has_last_trusted);
    EXPECT_EQ(r.last_trusted_age_frames, static_cast<long long>(i - 4));
    EXPECT_NEAR(r.last_trusted_age_s, t - run.sequence().frames[4].timestamp, 1e-9);
    EXPECT_LT(PositionDistance(r.world_from_cam, trusted), 1e-12) << "LOST must not move the pose";
    EXPECT_LT(PositionDistance(r.last_trusted_world_from_cam, trusted), 1e-12);
    EXPECT_TRUE(r.matched.empty());
  }
}

// A view that holds too few of the model's edges to fix the pose (the
// warehouse's aisle end, a box in front of the camera): the frame is DEGRADED
// at the belief moved by the odometry, right, and the track goes on from it;
// without dead reckoning the same frame is LOST (and a global search follows,
// which in this aisle finds only its copies).
TEST(IntegrityGate, TooFewEdgesInViewIsDeadReckonedNotLost) {
  sim::RunOptions options;
  options.frames = 50;
  options.seed = 1020;  // frame 47 shows 6 model edges, 3 of them matchable
  options.odometry_scale = 1.0;
  const SimulatedRun run("warehouse", options);
  for (const bool coast : {true, false}) {
    SCOPED_TRACE(coast ? "dead reckoning on" : "dead reckoning off");
    TrackerConfig config;
    if (!coast) config.coast.max_frames = 0;
    int coasted = 0, lost = 0;
    auto localizer = run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.status == TrackStatus::kLost) {
        ++lost;
        return;
      }
      if (r.path == "odometry") {
        ++coasted;
        EXPECT_EQ(r.status, TrackStatus::kDegraded);
        EXPECT_NE(r.reason.find("on the odometry alone"), std::string::npos);
        EXPECT_TRUE(r.matched.empty());
        EXPECT_LT(r.visible_edges, config.coast.max_visible_edges);
        EXPECT_GT(r.visible_edges, 0) << "the failed M4 reports what the belief put in view";
        EXPECT_GT(r.integrity.position_sigma_m, 0);
        EXPECT_FALSE(r.relocalization.has_value());
      }
      EXPECT_TRUE(run.Right(r.world_from_cam, i));
    });
    if (coast) {
      EXPECT_GE(coasted, 1);
      EXPECT_EQ(lost, 0);
      EXPECT_EQ(localizer->state().coasted_frames, 0) << "the image fixed the pose again";
    } else {
      EXPECT_EQ(coasted, 0);
      EXPECT_GE(lost, 1);
    }
  }

  // A fit of a few edges too poor to be tracked says as little as no fit:
  // frame 47 again, from the track's state before it, with a config under
  // which its 3 matches make a pose (3 tracked) but an error bound no fit meets.
  auto localizer = run.MakeLocalizer();
  localizer->Reset(run.sequence().initial_world_from_cam.value());
  const size_t few = 46;  // frame 47
  for (size_t i = 0; i < few; ++i) localizer->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
  for (const bool coast : {true, false}) {
    SCOPED_TRACE(coast ? "poor fit, dead reckoning on" : "poor fit, dead reckoning off");
    TrackerConfig strict;
    strict.status.min_matches_tracked = 3;
    strict.status.max_error_tracked_px = 1e-4;
    if (!coast) strict.coast.max_frames = 0;
    auto poor = run.MakeLocalizer(strict);
    poor->Restore(localizer->state());
    const StepResult r = poor->Step(run.Image(few), run.OdometryOf(few), run.sequence().frames[few].timestamp);
    SCOPED_TRACE(Describe(r, few));
    if (coast) {
      EXPECT_EQ(r.status, TrackStatus::kDegraded);
      EXPECT_EQ(r.path, "odometry");
      EXPECT_NE(r.reason.find("px > "), std::string::npos) << "the poor fit's error is the reason";
      EXPECT_TRUE(run.Right(r.world_from_cam, few));
    } else {
      EXPECT_EQ(r.status, TrackStatus::kLost);
    }
  }
}

// A plain wall at arm's length (the generated airlock-530, frames 13-20):
// the image shows 0-2 segments where the belief puts 2-5 model edges, a view
// with too few edges like any other. Dead reckoning, right, for at most
// coast.max_frames frames in a stretch, then LOST; never OK. (A black image
// where the belief puts many edges stays LOST: LostReportsTheLastTrustedPoseAndItsAge.)
TEST(IntegrityGate, ABlankViewWhereTheBeliefPutsFewEdgesIsDeadReckoned) {
  sim::RunOptions options;
  options.frames = 22;
  options.seed = 1060;
  options.odometry_scale = 1.0;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/airlock-530", options);
  // By default every blank frame is dead-reckoned; with a stretch of at most
  // 3, the rest are LOST.
  for (const int max_frames : {TrackerConfig{}.coast.max_frames, 3}) {
    SCOPED_TRACE("coast.max_frames " + std::to_string(max_frames));
    TrackerConfig config;
    config.coast.max_frames = max_frames;
    int blank = 0, coasted_blank = 0, coasted = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
        coasted = 0;
      }
      if (r.path == "odometry") ++coasted;
      EXPECT_LE(coasted, max_frames);
      if (r.segments >= 3) return;
      ++blank;
      EXPECT_NE(r.status, TrackStatus::kOk);
      if (r.path != "odometry") {
        EXPECT_EQ(r.status, TrackStatus::kLost);
        return;
      }
      ++coasted_blank;
      EXPECT_EQ(r.status, TrackStatus::kDegraded);
      EXPECT_NE(r.reason.find("segments detected"), std::string::npos) << "the blank view is the reason";
      EXPECT_LT(r.visible_edges, config.coast.max_visible_edges);
      EXPECT_GT(r.integrity.position_sigma_m, 0);
      EXPECT_TRUE(run.Right(r.world_from_cam, i));
    });
    EXPECT_GE(blank, 6) << "the fixture no longer faces the wall";
    if (max_frames >= blank) {
      EXPECT_EQ(coasted_blank, blank);
    } else {
      EXPECT_LE(coasted_blank, max_frames);
      EXPECT_LT(coasted_blank, blank) << "dead reckoning is bounded";
    }
  }
}

// The same wall with an odometry at 50 % of the motion (seed 1062): frame 14
// shows no segment at all where the belief puts 2 model edges. An image with
// nothing to match neither confirms nor contradicts the belief: the stretch
// goes on. (It was LOST, and every frame after, 27 in a row: a LOST frame
// ends dead reckoning for good.)
TEST(IntegrityGate, AnImageWithoutSegmentsDoesNotEndDeadReckoning) {
  sim::RunOptions options;
  options.frames = 22;
  options.seed = 1062;
  options.odometry_scale = 0.5;
  options.odometry_yaw_scale = 0.5;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/airlock-530", options);
  int empty = 0, lost = 0, coasted_right = 0;
  run.Track(TrackerConfig{}, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
    }
    if (r.status == TrackStatus::kLost) ++lost;
    if (r.path == "odometry" && run.Right(r.world_from_cam, i)) ++coasted_right;
    if (r.segments > 0) return;
    ++empty;
    EXPECT_EQ(r.status, TrackStatus::kDegraded);
    EXPECT_EQ(r.path, "odometry");
  });
  EXPECT_GE(empty, 1) << "the fixture no longer shows an empty image";
  EXPECT_EQ(lost, 0);
  EXPECT_GE(coasted_right, 8);
}

// The end of the generated corridor-564 (a fixture), odometry 75 %: the
// robot turns in front of the end wall, frames 52-72; the wall's door is as
// grey as the wall, and the belief puts 7-10 model edges in view of which the
// image shows 1-4. A fit too weak to move the track (frame 52: 5 matches at
// 1.8 px) starts the stretch on the odometry alone, two more (64-65) do not
// end it, and it ends after coast.max_frames dead-reckoned frames (70: LOST).
// With the limits before (5 frames, fewer than 8 edges in view, half of them
// seen) 18 frames were LOST. Since M3's pose is refined with the odometry's
// prior (2026-12-23) the stretch starts at frame 52 and 4 frames are LOST
// (69-72; 3 before), 74 of 80 right (72 before).
TEST(IntegrityGate, ATurnInFrontOfAPlainEndWallIsDeadReckoned) {
  sim::RunOptions options;
  options.frames = 80;
  options.seed = 1101;
  options.odometry_scale = 0.75;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/corridor-564", options);
  TrackerConfig before;
  before.coast.max_frames = 5;
  before.coast.max_visible_edges = 8;
  before.coast.min_matched_fraction = 0.5;
  for (const bool now : {true, false}) {
    SCOPED_TRACE(now ? "default limits" : "the limits before");
    const TrackerConfig config = now ? TrackerConfig{} : before;
    int lost = 0, coasted = 0, coasted_right = 0, in_stretch = 0, weak_then_coasted = 0;
    bool previous_weak = false;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.status == TrackStatus::kLost) ++lost;
      if (r.path == "odometry") {
        ++coasted;
        ++in_stretch;
        if (run.Right(r.world_from_cam, i)) ++coasted_right;
        if (previous_weak) ++weak_then_coasted;
        EXPECT_EQ(r.status, TrackStatus::kDegraded);
        EXPECT_GT(r.integrity.position_sigma_m, 0);
        EXPECT_LE(in_stretch, config.coast.max_frames);
      } else if (r.integrity.fused || r.status == TrackStatus::kLost) {
        in_stretch = 0;
      }
      previous_weak = r.status == TrackStatus::kDegraded && r.path != "odometry" && !r.integrity.fused;
    });
    if (now) {
      EXPECT_LE(lost, 4);
      EXPECT_GE(coasted, 12);
      EXPECT_GE(coasted_right, 10);
      EXPECT_GE(weak_then_coasted, 2) << "the stretch starts and goes on after weak fits";
    } else {
      EXPECT_GE(lost, 10) << "the fixture no longer needs the change";
    }
  }
}

// The generated warehouse-487 (a fixture) with paint beside the borders,
// odometry 75 %: at frames 15 and 17 the pose rests on the matches a
// parallel line beside could stand for (moved 3-6 cm without them), the
// frames after pass (the shift 1.4-1.6 cm), and with two passing frames
// enough, frame 19 was OK 4.9 cm off. After a pose that rested on its
// doubtful matches OK needs a third passing frame. Judged with the band test
// sparing doubtful matches (as before 2026-12-23): not sparing them keeps
// this run off the paint on its own (worst OK 0.9 cm with two passing frames
// enough), and the third frame must hold where it does not.
TEST(IntegrityGate, AfterAPoseThatRestedOnItsDoubtfulMatchesOkNeedsAThirdPassingFrame) {
  sim::RunOptions options;
  options.frames = 24;
  options.seed = 1113;
  options.odometry_scale = 0.75;
  options.stripes.inset_m = 0.03;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/warehouse-487", options);
  for (const bool now : {true, false}) {
    SCOPED_TRACE(now ? "default" : "two passing frames enough (as before)");
    TrackerConfig config;
    config.integrity.confirm_after_separation = now;
    config.face_border.spare_doubtful_matches = true;
    double worst_ok_m = 0;
    int third_pass_waits = 0, ok = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        ++ok;
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
        worst_ok_m = std::max(worst_ok_m, PositionDistance(r.world_from_cam, run.Truth(i)));
      }
      if (r.reason.find("a pose that rested on its doubtful matches came before") != std::string::npos) {
        EXPECT_EQ(r.status, TrackStatus::kDegraded);
        EXPECT_TRUE(r.integrity.fused);
        ++third_pass_waits;
      }
    });
    if (now) {
      EXPECT_GE(third_pass_waits, 1);
      EXPECT_LT(worst_ok_m, 0.03);
      EXPECT_GE(ok, 2) << "the track still says OK where the separation holds";
    } else {
      EXPECT_EQ(third_pass_waits, 0);
      EXPECT_GT(worst_ok_m, 0.04) << "the fixture no longer needs the change";
    }
  }
}

// The generated hall-625 (a fixture) with paint beside the borders, odometry
// 75 %: from frame 14 the view holds 8-10 model edges and M4 from the
// prediction is not accepted; M3's triplets include stripes' sides, and its
// pose, refined on 5-7 matches, settled 7-13 cm and 1-1.7 deg off (DEGRADED:
// the checks held; 20 of the first 30 frames right). Refined again with the
// odometry's prior where it agrees with the prediction, the direction the few
// matches leave free follows the odometry.
TEST(OdometryPrior, M3sPoseIsRefinedWithItWhereTheImageAgrees) {
  sim::RunOptions options;
  options.frames = 30;
  options.seed = 1113;
  options.odometry_scale = 0.75;
  options.stripes.inset_m = 0.03;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/hall-625", options);
  int m3_frames = 0;
  const int now = run.RightFrames(TrackerConfig{}, [&](size_t, const StepResult& r) {
    m3_frames += r.path == "prediction+m3" ? 1 : 0;
  });
  TrackerConfig before;
  before.integrity.m3_odometry_prior = false;
  const int without = run.RightFrames(before);
  SCOPED_TRACE("right frames of 30: " + std::to_string(now) + ", M3's pose without the prior " +
               std::to_string(without));
  EXPECT_GE(m3_frames, 5) << "the fixture no longer goes through M3";
  EXPECT_GE(now, 26);
  EXPECT_LE(without, 23) << "the fixture no longer shows the case";
}

// The generated warehouse-639 (a fixture), odometry 100 %: from frame 16 the
// view holds 5-7 model edges, 2 of them matched; the robot is dead-reckoned
// (2-3 cm off). The global search during the stretch answers AMBIGUOUS with
// candidates 1-3 m away, the best with 8 matches but 2.0 px of error over 28 %
// of its view: no place shown as an OK pose would show it. Such candidates
// ended the stretch (frames 20-22 LOST, the track waiting for them to be told
// apart); now the stretch goes on until the image fixes the pose (frame 23).
TEST(IntegrityGate, CandidatesThatFitPoorlyDoNotEndDeadReckoning) {
  sim::RunOptions options;
  options.frames = 26;
  options.seed = 1130;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/warehouse-639", options);
  const TrackerConfig config;
  int lost = 0, coasted = 0, poor_candidates_while_coasting = 0;
  run.Track(config, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
    }
    if (r.status == TrackStatus::kLost) ++lost;
    if (r.path != "odometry") return;
    ++coasted;
    EXPECT_EQ(r.status, TrackStatus::kDegraded);
    EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "dead reckoning went astray";
    if (!r.relocalization || r.relocalization->status != RelocalizeStatus::kAmbiguous) return;
    const PoseHypothesis& best = r.relocalization->hypotheses.front();
    if (best.matches >= config.status.min_matches_ok &&
        (best.mean_error_px > config.status.max_error_ok_px || best.coverage < config.integrity.min_coverage_ok)) {
      ++poor_candidates_while_coasting;
    }
  });
  EXPECT_GE(poor_candidates_while_coasting, 1) << "the fixture no longer shows the case";
  EXPECT_GE(coasted, 6);
  EXPECT_EQ(lost, 0);
}

// The generated warehouse-539 (a fixture) with an odometry that reports 150 %
// of the motion, 24 frames: rendered once for the tests that read it.
const SimulatedRun& Warehouse539OverReportingByHalf() {
  static const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/warehouse-539", [] {
    sim::RunOptions options;
    options.frames = 24;
    options.seed = 2050;
    options.odometry_scale = 1.5;
    return options;
  }());
  return run;
}

// A relocalization that one image told from its symmetric copy is tested
// against that copy over the next frames before it may be OK. The generated
// warehouse-539 with an odometry that over-reports by half: the track is
// refused from frame 2 on, and the global search at frame 8 answers the
// truth's half-turn copy, 4.6 m off, explaining 1.67 times the truth (the
// model lacks the truth's end of the aisle, which looks like the end it
// has). With the copy threshold at 0.75 (the default before) the answer is
// unique: confirmed by 2 consistent frames only, it was OK 4.6 m off for 71
// frames; now it is unverified. By default (0.5) the answer is AMBIGUOUS.
// The refusals came from the calibration's start at its range's middle; the
// scale search (next test) mends them, so this test goes without it, and
// with the parallel-line limit of the day it was found (12 px; at 16 the
// same run's global searches are ambiguous instead, no copy unique), and
// M3's pose without the odometry's prior (with it the refusals are mended
// too, and the track never needs the global search).
TEST(IntegrityGate, ARelocalizationToldFromItsCopyByOneImageIsTestedBeforeOk) {
  const SimulatedRun& run = Warehouse539OverReportingByHalf();
  for (const double copy_threshold : {0.75, TrackerConfig{}.relocalization.symmetric_ambiguity_ratio}) {
    SCOPED_TRACE("symmetric_ambiguity_ratio " + std::to_string(copy_threshold));
    TrackerConfig config;
    config.odometry.scale_search_steps = 1;
    config.face_border.max_gap_px = 12;
    config.integrity.m3_odometry_prior = false;
    config.relocalization.symmetric_ambiguity_ratio = copy_threshold;
    int relocalized_wrong = 0, doubted = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.path == "global" && !run.Right(r.world_from_cam, i)) ++relocalized_wrong;
      doubted += r.reason.find("from a symmetric copy explaining half as much") != std::string::npos;
    });
    if (copy_threshold > 0.5) {
      EXPECT_GE(relocalized_wrong, 1) << "the fixture no longer relocalizes to the copy";
      EXPECT_GE(doubted, 3);
    } else {
      EXPECT_EQ(doubted, 0) << "no unique answer has a copy at half its score";
    }
  }
}

// An odometry that over-reports by half, before any step has taught its
// scale: the calibration's start (the middle of its range, 1.33 times the
// odometry) predicts twice the true step, farther than M4 converges on this
// warehouse's shelves. Searching the scale over its range on that step puts
// the prediction where the image is explained best: every frame is right
// (frames 2-8 OK), and the scale is learnt. Without the search (the run of
// the test above) frames 2-8 are not OK and right, when M3's pose is also
// fitted without the odometry's prior (with it, M3's pose mends those frames
// too: 7 of them OK and right).
TEST(IntegrityGate, AnOdometryOverReportingByHalfIsCalibratedFromItsFirstStep) {
  const SimulatedRun& run = Warehouse539OverReportingByHalf();
  for (const int search_steps : {TrackerConfig{}.odometry.scale_search_steps, 1}) {
    SCOPED_TRACE("scale_search_steps " + std::to_string(search_steps));
    TrackerConfig config;
    config.odometry.scale_search_steps = search_steps;
    config.integrity.m3_odometry_prior = search_steps > 1;
    int right_frames = 0, early_ok_right = 0;
    double scale = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      const bool right = run.Right(r.world_from_cam, i);
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(right) << "a wrong pose reported OK";
      }
      right_frames += r.status != TrackStatus::kLost && right;
      if (i >= 1 && i <= 7) early_ok_right += r.status == TrackStatus::kOk && right;
      // The search runs on the first step only (it teaches the scale), from
      // the calibration's start and the 5 scales (of the distance, times 5
      // of the heading when the step turns).
      if (search_steps > 1 && i == 1) {
        EXPECT_TRUE(r.integrity.scale_search_starts == 1 + search_steps ||
                    r.integrity.scale_search_starts == 1 + search_steps * search_steps)
            << r.integrity.scale_search_starts;
      } else {
        EXPECT_EQ(r.integrity.scale_search_starts, 0);
      }
      scale = r.integrity.odometry_scale;
    });
    if (search_steps > 1) {
      EXPECT_EQ(right_frames, static_cast<int>(run.size()));
      EXPECT_EQ(early_ok_right, 7);
      EXPECT_NEAR(scale, 1.0 / 1.5, 0.03);
    } else {
      EXPECT_EQ(early_ok_right, 0) << "the fixture no longer needs the search";
    }
  }
}

// A pose that rests on one match is not OK, whether or not that match is
// among the longest: on corridor-560 (a generated site kept as a fixture)
// frame 9 slides 7.6 cm along the corridor on a near edge's match that is not
// among the 3 longest lines; without it the pose moves 5.5 cm. The
// linearised leave-one-out finds it among the 3 that hold the pose most
// (integrity.leave_out_strongest); with 0 (the longest only, as before)
// frame 9 was OK 7.6 cm off.
TEST(IntegrityGate, APoseThatRestsOnOneMatchIsNotOkThoughTheMatchIsShort) {
  sim::RunOptions options;
  options.frames = 12;
  options.seed = 1061;
  options.odometry_scale = 0.75;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/corridor-560", options);
  for (const int strongest : {TrackerConfig{}.integrity.leave_out_strongest, 0}) {
    SCOPED_TRACE("leave_out_strongest " + std::to_string(strongest));
    TrackerConfig config;
    config.integrity.leave_out_strongest = strongest;
    int ok = 0, wrong_ok = 0, held_by_one = 0;
    run.Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      ok += r.status == TrackStatus::kOk;
      wrong_ok += r.status == TrackStatus::kOk && !run.Right(r.world_from_cam, i);
      held_by_one += r.reason.find("the pose rests on one of its matches") != std::string::npos;
    });
    EXPECT_GE(ok, 5);
    if (strongest > 0) {
      EXPECT_EQ(wrong_ok, 0);
      EXPECT_GE(held_by_one, 1);
    } else {
      EXPECT_GE(wrong_ok, 1) << "the fixture no longer needs the strongest matches left out";
    }
  }
}

// Frames refused only as too noisy while they match most of the visible
// edges where the belief puts them (here: an error bound no fit can meet)
// leave the belief standing: the track follows it, right, and no global
// search is started, which in a symmetric site would only find its copies.
TEST(IntegrityGate, NoisyFitsOfThePredictedViewDoNotStartAGlobalSearch) {
  sim::RunOptions options;
  options.frames = 8;
  options.seed = 13;
  const SimulatedRun run("airlock", options);
  TrackerConfig config;
  config.status.max_error_ok_px = 0.01;
  int refused_noisy = 0;
  auto localizer = run.Track(config, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    EXPECT_NE(r.status, TrackStatus::kOk);
    EXPECT_NE(r.status, TrackStatus::kLost);
    EXPECT_FALSE(r.relocalization.has_value()) << "a global search was started";
    EXPECT_NE(r.path, "global");
    EXPECT_FALSE(r.integrity.fused);
    EXPECT_GE(r.integrity.coverage, 0.5);
    EXPECT_NE(r.reason.find("mean error"), std::string::npos);
    EXPECT_TRUE(run.Right(r.world_from_cam, i));
    ++refused_noisy;
  });
  EXPECT_EQ(refused_noisy, static_cast<int>(run.size()));
  EXPECT_EQ(localizer->state().consecutive_unfused, static_cast<int>(run.size()));
  EXPECT_EQ(localizer->state().unfused_doubtful, 0);

  // Counting every refusal, as before: the same frames start one.
  config.relocalization.supporting_coverage = 2;
  auto counting = run.MakeLocalizer(config);
  counting->Reset(run.sequence().initial_world_from_cam.value());
  bool searched = false;
  for (size_t i = 0; i < run.size() && !searched; ++i) {
    searched = counting->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp)
                   .relocalization.has_value();
  }
  EXPECT_TRUE(searched);
}

// A fit refused only as too weak (here: an error bound no fit meets) that
// agrees with a standing belief reports the belief and the fit weighed by
// their information, not the fit alone; its sigma covers the fit; the track
// goes on from the belief either way (integrity.report_weighed_weak_fit).
TEST(IntegrityGate, AWeakFitThatAgreesWithTheBeliefReportsThemWeighed) {
  sim::RunOptions options;
  options.frames = 10;
  options.seed = 13;
  const SimulatedRun run("airlock", options);
  auto localizer = run.MakeLocalizer();
  localizer->Reset(run.sequence().initial_world_from_cam.value());
  const size_t weak = 6;
  for (size_t i = 0; i < weak; ++i) localizer->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
  ASSERT_TRUE(localizer->state().previous_fused);

  std::vector<StepResult> results;
  std::vector<Rigid3> beliefs;
  for (const bool weighed : {true, false}) {
    TrackerConfig strict;
    strict.status.max_error_ok_px = 0.01;
    strict.integrity.report_weighed_weak_fit = weighed;
    auto refusing = run.MakeLocalizer(strict);
    refusing->Restore(localizer->state());
    for (size_t i = weak; i < weak + 2; ++i) {
      results.push_back(refusing->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp));
      beliefs.push_back(refusing->state().filter.world_from_cam);
      const StepResult& r = results.back();
      SCOPED_TRACE(std::string(weighed ? "weighed, " : "the fit's pose, ") + Describe(r, i));
      EXPECT_EQ(r.status, TrackStatus::kDegraded);
      EXPECT_FALSE(r.integrity.fused);
      EXPECT_NE(r.reason.find("mean error"), std::string::npos);
      EXPECT_EQ(r.reason.find("the pose reported is the fit weighed against the odometry's belief") != std::string::npos, weighed);
      EXPECT_TRUE(run.Right(r.world_from_cam, i));
    }
  }
  for (size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE("frame " + std::to_string(weak + k + 1));
    const Rigid3& mean = results[k].world_from_cam;
    const Rigid3& fit = results[k + 2].world_from_cam;
    const Rigid3& belief = beliefs[k];
    EXPECT_TRUE(belief.translation.isApprox(beliefs[k + 2].translation, 1e-12)) << "the track went on alike";
    const double apart = PositionDistance(fit, belief);
    ASSERT_GT(apart, 1e-4) << "the fit and the belief differ";
    EXPECT_LT(PositionDistance(mean, belief), apart);
    EXPECT_LT(PositionDistance(mean, fit), apart);
    EXPECT_GT(PositionDistance(mean, fit), 1e-4) << "the belief weighs";
    EXPECT_GE(results[k].integrity.position_sigma_m, PositionDistance(mean, fit));
    EXPECT_EQ(results[k].matched.size(), results[k + 2].matched.size()) << "the fit's matches are reported";
  }
}

// A robot carried elsewhere unseen: not OK on the first frame after, OK at
// the right place again within 10 frames, no wrong OK on the way.
TEST(Kidnap, NotOkAtOnceThenRightAgainWithinTenFrames) {
  sim::RunOptions options;
  options.frames = 40;
  options.seed = 13;
  options.odometry_scale = 0.75;
  options.kidnaps = {{15, 32}};
  const SimulatedRun run("airlock", options);
  int first_right_after = -1, ok_before = 0;
  bool ok_just_before = false;
  run.Track(TrackerConfig{}, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    const bool right = run.Right(r.world_from_cam, i);
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(right) << "a wrong pose reported OK";
    }
    if (i < 15) {
      EXPECT_NE(r.status, TrackStatus::kLost);
      EXPECT_TRUE(right);
      ok_before += r.status == TrackStatus::kOk;
    }
    if (i == 14) ok_just_before = r.status == TrackStatus::kOk;
    if (i == 15) {
      EXPECT_NE(r.status, TrackStatus::kOk) << "the carry went unnoticed";
    }
    if (i > 15 && first_right_after < 0 && r.status == TrackStatus::kOk && right) {
      first_right_after = static_cast<int>(i) - 14;
    }
  });
  EXPECT_GE(ok_before, 10) << "of 15 before the carry";
  EXPECT_TRUE(ok_just_before) << "the frame before the carry was not OK: the test shows nothing";
  ASSERT_GT(first_right_after, 0) << "never OK again";
  EXPECT_LE(first_right_after, 10);
}

// A robot carried into a poor view (the generated hall-585, a fixture,
// odometry 75 %, carried after frame 55 back to path position 10): the belief
// puts 7-9 model edges in view and the image shows 3 of them, so the frames
// after the carry are dead-reckoned, but the stretch searches as LOST frames
// do, and the search's answer (a pose showing the new place, not the belief)
// ends it: at most 3 dead-reckoned frames far from the truth, right again
// within 10 frames. With the wide limits and no search during a stretch, the
// carried robot was dead-reckoned 1 m off for 10 frames and more. Judged with
// M3's pose fitted without the odometry's prior (as before 2026-12-23): with
// it the track before the first carry differs (frame 23 2 cm off, 8 cm
// before), the candidates after that carry are never told apart (at frame 43
// before), and after the second the first right frame is 71 (61 before), with
// no stretch on the odometry: a loss on this run (bench/README.md; over bench
// i's 120 kidnaps none in the counts).
TEST(Kidnap, AStretchOnTheOdometryAloneEndsWhenTheSearchShowsAnotherPlace) {
  sim::RunOptions options;
  options.frames = 80;
  options.seed = 2007;
  options.odometry_scale = 0.75;
  options.kidnaps = {{25, 50}, {55, 10}};
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/hall-585", options);
  int far_in_a_row = 0, most_far_in_a_row = 0, searched_in_stretch = 0, first_right_after = -1;
  TrackerConfig config;
  config.integrity.m3_odometry_prior = false;
  run.Track(config, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    const bool right = run.Right(r.world_from_cam, i);
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(right) << "a wrong pose reported OK";
    }
    const bool far = r.path == "odometry" && PositionDistance(r.world_from_cam, run.Truth(i)) > 0.25;
    far_in_a_row = far ? far_in_a_row + 1 : 0;
    most_far_in_a_row = std::max(most_far_in_a_row, far_in_a_row);
    if (r.path == "odometry" && r.reason.find("frames on the odometry alone)") != std::string::npos) {
      ++searched_in_stretch;
    }
    if (i > 55 && first_right_after < 0 && r.status != TrackStatus::kLost && right) {
      first_right_after = static_cast<int>(i) - 54;
    }
  });
  EXPECT_GE(searched_in_stretch, 1) << "no search during a stretch: the fixture changed";
  EXPECT_LE(most_far_in_a_row, 3);
  ASSERT_GT(first_right_after, 0) << "never right again";
  EXPECT_LE(first_right_after, 10);
}

// The warehouse repeats its cabinets and reads the same from either end of
// its aisle. Tracked from a known start with odometry at 50 % in distance
// and heading, no frame is OK at a wrong place and the track holds; started
// from nowhere, the first frames are ambiguous, not a guess, and no copy of
// the pose is ever reported OK.
TEST(Ambiguity, WarehouseNeverReportsAWrongPoseOk) {
  const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "warehouse");
  const std::vector<StructureSymmetry> symmetries = FindStructureSymmetries(LoadSiteModel(site.model_path));
  bool period = false, half_turn = false;
  for (const StructureSymmetry& s : symmetries) {
    period = period || s.kind == StructureSymmetry::Kind::kTranslation;
    half_turn = half_turn || s.kind == StructureSymmetry::Kind::kHalfTurn;
  }
  EXPECT_TRUE(period);
  EXPECT_TRUE(half_turn);

  sim::RunOptions options;
  options.frames = 30;
  options.seed = 14;
  options.odometry_scale = 0.5;
  options.odometry_yaw_scale = 0.5;
  const SimulatedRun run("warehouse", options);
  for (const bool global : {false, true}) {
    SCOPED_TRACE(global ? "from nowhere" : "from the first pose");
    auto localizer = run.MakeLocalizer();
    if (global) {
      localizer->ResetGlobal();
    } else {
      localizer->Reset(run.sequence().initial_world_from_cam.value());
    }
    int right = 0;
    for (size_t i = 0; i < run.size(); ++i) {
      const StepResult r = localizer->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.status != TrackStatus::kLost && run.Right(r.world_from_cam, i)) ++right;
      if (global && i == 0) {
        EXPECT_NE(r.status, TrackStatus::kOk);
        EXPECT_NE(r.reason.find("AMBIGUOUS"), std::string::npos);
        ASSERT_TRUE(r.relocalization.has_value());
        EXPECT_GE(r.relocalization->hypotheses.size(), 2u);
      }
    }
    if (!global) {
      EXPECT_GE(right, 27) << "of " << run.size();
    }
  }
}

// A robot carried one cabinet along the aisle sees what the odometry
// expects: the track would take the image at the belief's place, one period
// off, and the given copy is tracked OK (nothing could tell). Once a global
// localization that ran on the belief's doubts has answered AMBIGUOUS (the
// truth and its copy), the pose the belief picks is unverified: the track
// goes on from it, never OK while its copy explains the images alike.
TEST(Ambiguity, APoseTheBeliefPicksAmongAmbiguousCandidatesIsNotOk) {
  const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "warehouse");
  std::optional<Rigid3> along;
  for (const StructureSymmetry& s : FindStructureSymmetries(LoadSiteModel(site.model_path))) {
    if (s.kind == StructureSymmetry::Kind::kTranslation) along = s.Moves().front();
  }
  ASSERT_TRUE(along.has_value());
  sim::RunOptions options;
  options.frames = 10;
  options.seed = 20;  // mid-aisle: the copy's view is the truth's
  const SimulatedRun run("warehouse", options);
  const Rigid3 copy = *along * run.Truth(0);
  ASSERT_GT(PositionDistance(copy, run.Truth(0)), 0.5);
  for (const bool doubted : {false, true}) {
    SCOPED_TRACE(doubted ? "after an ambiguous global localization" : "a given pose");
    auto localizer = run.MakeLocalizer();
    localizer->Reset(copy);
    if (doubted) {
      RelocalizeResult ambiguous;
      ambiguous.status = RelocalizeStatus::kAmbiguous;
      for (const Rigid3& pose : {copy, run.Truth(0)}) {
        PoseHypothesis h;
        h.world_from_cam = pose;
        h.score = 1;
        ambiguous.hypotheses.push_back(h);
      }
      localizer->AcceptRelocalization(ambiguous, localizer->state().steps);
      ASSERT_EQ(localizer->state().candidates.size(), 2u);
    }
    int wrong_ok = 0, taken = 0;
    for (size_t i = 0; i < run.size(); ++i) {
      const StepResult r = localizer->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
      SCOPED_TRACE(Describe(r, i));
      wrong_ok += r.status == TrackStatus::kOk && !run.Right(r.world_from_cam, i);
      taken += r.status != TrackStatus::kLost;
      if (doubted && r.status == TrackStatus::kDegraded) {
        EXPECT_NE(r.reason.find("unverified: the belief picked it"), std::string::npos);
      }
    }
    if (doubted) {
      EXPECT_EQ(wrong_ok, 0) << "a copy the belief picked was reported OK";
      EXPECT_EQ(taken, static_cast<int>(run.size())) << "the track goes on from the pose it took, not OK";
    } else {
      EXPECT_GE(wrong_ok, 5) << "the given copy was not tracked OK: the test shows nothing";
    }
  }
}

// Global localization from one frame of each built-in site: OK at the right
// pose, or AMBIGUOUS with the right pose among the hypotheses; never OK
// elsewhere. The airlock is not symmetric: it must be found.
TEST(GlobalLocalization, FramesOfEachBuiltInSite) {
  struct Case {
    const char* site;
    std::vector<size_t> frames;
    bool must_be_ok;
  };
  for (const Case& c : {Case{"airlock", {2, 11}, true}, Case{"corridor", {5}, false}, Case{"warehouse", {7}, false}}) {
    sim::RunOptions options;
    options.frames = 12;
    options.seed = 15;
    const SimulatedRun run(c.site, options);
    auto localizer = run.MakeLocalizer();
    for (const size_t i : c.frames) {
      const RelocalizeResult r = localizer->Relocalize(run.Image(i));
      SCOPED_TRACE(std::string(c.site) + " frame " + std::to_string(i + 1) + " " + ToString(r.status) + ": " +
                   r.reason);
      bool among = false;
      for (const PoseHypothesis& h : r.hypotheses) among = among || run.Right(h.world_from_cam, i);
      const double symmetric_limit = TrackerConfig{}.relocalization.symmetric_ambiguity_ratio;
      switch (r.status) {
        case RelocalizeStatus::kOk:
          EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
          // What decided it is reported, and below the limits.
          EXPECT_LT(r.runner_up_ratio, RelocalizeOptions{}.ambiguity_ratio);
          EXPECT_LT(r.symmetric_ratio, symmetric_limit);
          EXPECT_GT(r.hypotheses.front().score, 0);
          // ...and the winner holds without any one of its matches or any
          // pair of those that pull it most.
          ASSERT_TRUE(std::isfinite(r.separation.leave_out_shift_m));
          ASSERT_TRUE(std::isfinite(r.separation.pair_out_shift_m));
          EXPECT_FALSE(r.separation.Exceeds(TrackerConfig{}.integrity));
          break;
        case RelocalizeStatus::kAmbiguous:
          EXPECT_FALSE(c.must_be_ok);
          EXPECT_GE(r.hypotheses.size(), 2u);
          EXPECT_TRUE(among) << "the truth is not among the hypotheses";
          EXPECT_TRUE(r.runner_up_ratio >= RelocalizeOptions{}.ambiguity_ratio ||
                      r.symmetric_ratio >= symmetric_limit)
              << r.runner_up_ratio << " " << r.symmetric_ratio;
          break;
        case RelocalizeStatus::kFailed:
          ADD_FAILURE() << "failed";
          break;
      }
    }
  }
}

// No pose at all: `ResetGlobal`, and the tracker finds itself from the images.
TEST(GlobalLocalization, TrackerStartsWithoutAPose) {
  sim::RunOptions options;
  options.frames = 20;
  options.seed = 16;
  const SimulatedRun run("airlock", options);
  int ok_right = 0;
  run.TrackFromNothing({}, 0, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      ++ok_right;
    }
  });
  EXPECT_GE(ok_right, 10);  // of 20 (12 on seed 16; the first two are confirming)
}

// The generated hall-641 (a fixture), no first pose, an odometry that is
// right (100 %): a sparse hall, 1-13 model edges in view. The first frame's
// search gives one candidate, right but loosely fixed. Before a fused step has
// taught the odometry's scale, the calibration is its range's middle (1.33):
// moved by it the candidate was 9 cm off on the next frame, 18 cm on the one
// after, M4 found no pose from there and it was dropped; the run stayed LOST
// or took wrong candidates (4 of 41 edges matched, metres off) for 80 frames.
// Candidates are now moved at each scale the track's scale search tries.
TEST(GlobalLocalization, CandidatesFollowTheOdometryBeforeItsScaleIsLearnt) {
  sim::RunOptions options;
  options.frames = 80;  // g's run (the path's pace depends on its length); its first 8 frames
  options.seed = 1030;
  options.odometry_scale = 1.0;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/hall-641", options);
  // scale_search_steps 1: no scale is searched, by the track or for the
  // candidates (as the candidates were moved before).
  for (const int steps : {TrackerConfig{}.odometry.scale_search_steps, 1}) {
    SCOPED_TRACE("scale_search_steps " + std::to_string(steps));
    TrackerConfig config;
    config.odometry.scale_search_steps = steps;
    int right = 0;
    run.TrackFromNothing(config, 8, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.status == TrackStatus::kLost) return;
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported";
      ++right;
    });
    if (steps > 1) {
      EXPECT_GE(right, 3) << "the candidate was lost";  // frames 4-7 (5 before the candidate is adopted)
    } else {
      EXPECT_EQ(right, 0) << "the fixture no longer needs the change";
    }
  }
}

// The built-in warehouse, no first pose, odometry at 50 %: the first frame's
// candidates are the truth and copies of it along the aisle; one of the
// copies, 19 cm and 2.4 deg off, explains the most of frames 2-8, at 1.7-2.2 px
// of mean error. It was adopted on frame 8 (4 times the next one's
// evidence), refused on the next frames, and the track LOST until frame 27.
// A candidate is adopted only on a frame it fits as an OK pose must
// (relocalization.adopt_fitting_only); until then the frame is LOST and says
// why, and the truth is adopted once the images tell it apart.
TEST(GlobalLocalization, ACandidateThatFitsItsImagePoorlyIsNotAdopted) {
  sim::RunOptions options;
  options.frames = 80;  // g's run (the path's pace depends on its length); its first 22 frames
  options.seed = 1022;
  options.odometry_scale = 0.5;
  const SimulatedRun run("warehouse", options);
  for (const bool fitting_only : {true, false}) {
    SCOPED_TRACE(fitting_only ? "adopt_fitting_only" : "any fit adopted");
    TrackerConfig config;
    config.relocalization.adopt_fitting_only = fitting_only;
    int poor_leads = 0, adopted_wrong = 0, adopted_right = 0;
    run.TrackFromNothing(config, 22, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      poor_leads += r.reason.find("fits this image poorly") != std::string::npos;
      if (r.path != "global") return;
      ++(run.Right(r.world_from_cam, i) ? adopted_right : adopted_wrong);
    });
    if (fitting_only) {
      EXPECT_GE(poor_leads, 1) << "the fixture no longer shows the case";
      EXPECT_EQ(adopted_wrong, 0);
      EXPECT_GE(adopted_right, 1);
    } else {
      EXPECT_GE(adopted_wrong, 1) << "the fixture no longer needs the rule";
    }
  }
}

// The generated warehouse-631 (a fixture: a partial model of a repetitive
// aisle), no first pose, odometry at 50 %. From frame 47 the track holds a
// candidate 3-13 m and 180 deg off: the truth is its half-turn copy, which
// faces the aisle's end the model lacks. With candidates moved at the
// odometry's scales (above) and rivals beyond the motion's bounds dropped,
// the wrong pose was "told" from its copies and OK 3-6 m off from frame 74;
// copies beyond the bounds that explain the image alike now keep it
// unverified (next test). The pose under test says how far off it may be.
TEST(GlobalLocalization, APartialRepetitiveModelFromNothingIsNotOkWrong) {
  sim::RunOptions options;
  options.frames = 80;
  options.seed = 1052;
  options.odometry_scale = 0.5;
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/warehouse-631", options);
  int far_unverified = 0, far_unverified_within_3_sigma = 0;
  run.TrackFromNothing({}, 0, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
    }
    const double off_m = PositionDistance(r.world_from_cam, run.Truth(i));
    if (r.status == TrackStatus::kDegraded && off_m > 0.5 && r.reason.find("unverified") != std::string::npos) {
      ++far_unverified;
      far_unverified_within_3_sigma += off_m <= 3 * r.integrity.position_sigma_m;
    }
  });
  EXPECT_GE(far_unverified, 10) << "the fixture no longer shows the case";
  EXPECT_GE(far_unverified_within_3_sigma, far_unverified * 3 / 4);  // 26 of 30 when written
}

// The generated corridor-576 (a fixture), odometry 75 %, carried after frame
// 25 to path position 50 and after 55 to position 10 (bench i's run). After
// the second carry the track adopts a candidate 7.4 m and 180 deg off (frame
// 63): the truth is its half-turn copy, which explains as much of the image
// (1.09 times its support) but lies beyond the motion's bounds from the
// previous pose, and rivals out of bounds were dropped: with none left the
// pose was "told" from its copies on two frames and OK 180 deg off from frame
// 72. A pose under test now counts such copies against it: unverified, its
// sigma spanning them.
TEST(Kidnap, ACopyBeyondTheMotionsBoundsKeepsAPoseUnderTestUnverified) {
  sim::RunOptions options;
  options.frames = 80;
  options.seed = 2010;
  options.odometry_scale = 0.75;
  options.kidnaps = {{25, 50}, {55, 10}};
  const SimulatedRun run(std::string(ULYSSE_SOURCE_DIR) + "/tests/data/sites/corridor-576", options);
  int far_unverified = 0, far_unverified_within_3_sigma = 0;
  run.Track({}, [&](size_t i, const StepResult& r) {
    SCOPED_TRACE(Describe(r, i));
    if (r.status == TrackStatus::kOk) {
      EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
    }
    const double off_m = PositionDistance(r.world_from_cam, run.Truth(i));
    if (i > 55 && r.status == TrackStatus::kDegraded && off_m > 0.5 && r.reason.find("unverified") != std::string::npos) {
      ++far_unverified;
      far_unverified_within_3_sigma += off_m <= 3 * r.integrity.position_sigma_m;
    }
  });
  EXPECT_GE(far_unverified, 5) << "the fixture no longer shows the case";
  EXPECT_EQ(far_unverified_within_3_sigma, far_unverified) << "a pose under test said it was surer than it is";
}

// Steps through the run until an ambiguous answer's candidate is adopted
// (path "global"): every frame before is LOST, the adopted pose is right and
// not yet OK (confirmed over the next frames first). `after_each` runs after
// every step. Returns the frame it was adopted on, -1 if none.
int StepUntilAdopted(const SimulatedRun& run, Localizer& localizer, const std::function<void()>& after_each = {}) {
  for (size_t i = 0; i < run.size(); ++i) {
    const StepResult r = localizer.Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
    SCOPED_TRACE(Describe(r, i));
    if (after_each) after_each();
    if (r.path == "global") {
      EXPECT_TRUE(run.Right(r.world_from_cam, i));
      EXPECT_NE(r.status, TrackStatus::kOk);
      return static_cast<int>(i);
    }
    EXPECT_EQ(r.status, TrackStatus::kLost);
  }
  return -1;
}

// Two candidates of an ambiguous answer that M4 pulls onto the same pose
// are one: it is adopted once it has been checked over the frames, instead
// of two copies that never tell themselves apart.
TEST(GlobalLocalization, CandidatesThatConvergeOnOnePoseAreOne) {
  sim::RunOptions options;
  options.frames = 8;
  options.seed = 17;
  const SimulatedRun run("airlock", options);
  auto localizer = run.MakeLocalizer();
  localizer->ResetGlobal();
  const Rigid3 truth = run.sequence().initial_world_from_cam.value();
  RelocalizeResult ambiguous;
  ambiguous.status = RelocalizeStatus::kAmbiguous;
  for (const double side_m : {-0.1, 0.1}) {
    PoseHypothesis h;
    h.world_from_cam = Rigid3(truth.rotation, truth.translation + Vector3(side_m, 0, 0));
    h.score = 1;
    ambiguous.hypotheses.push_back(h);
  }
  localizer->AcceptRelocalization(ambiguous, localizer->state().steps);
  ASSERT_EQ(localizer->state().candidates.size(), 2u);
  const int adopted_at = StepUntilAdopted(run, *localizer, [&] {
    EXPECT_LE(localizer->state().candidates.size(), 1u) << "the two copies were kept apart";
  });
  EXPECT_EQ(adopted_at, 2) << "adopted after the 3 frames a candidate is checked over";
}

// An ambiguous answer's candidate that explains the most of every image is
// adopted after the 3 frames it is checked over, without waiting for 4 times
// its rival's evidence, when the search left no candidate out; among a set
// cut short (more poses explained the image alike than are kept, as a
// warehouse's periodic copies do) the lead proves nothing and only the
// evidence ratio decides.
TEST(GlobalLocalization, ACandidateThatLeadsEveryFrameIsAdoptedWhenNoneWasLeftOut) {
  sim::RunOptions options;
  options.frames = 8;
  options.seed = 18;
  const SimulatedRun run("corridor", options);
  // The search's own hypotheses on the first frame: the truth first, then
  // wrong poses along the corridor, five of them at 60-68 % of its score
  // (already a set cut short). The set is made complete by weakening all but
  // the first 4 below the share a candidate needs.
  RelocalizeResult answer = run.MakeLocalizer()->Relocalize(run.Image(0));
  ASSERT_GE(answer.hypotheses.size(), 5u);
  ASSERT_TRUE(run.Right(answer.hypotheses.front().world_from_cam, 0));
  for (size_t i = 1; i < 4; ++i) ASSERT_FALSE(run.Right(answer.hypotheses[i].world_from_cam, 0));
  for (size_t i = 4; i < answer.hypotheses.size(); ++i) {
    answer.hypotheses[i].score = std::min(answer.hypotheses[i].score, 0.5 * answer.hypotheses.front().score);
  }
  answer.status = RelocalizeStatus::kAmbiguous;
  for (const bool cut_short : {false, true}) {
    SCOPED_TRACE(cut_short ? "a set cut short" : "a complete set");
    RelocalizeResult ambiguous = answer;
    // Cut short: one more pose with the share than the 4 the tracker keeps.
    if (cut_short) ambiguous.hypotheses[4].score = 0.65 * ambiguous.hypotheses.front().score;
    auto localizer = run.MakeLocalizer();
    localizer->ResetGlobal();
    localizer->AcceptRelocalization(ambiguous, localizer->state().steps);
    EXPECT_EQ(localizer->state().candidates.size(), 4u);
    EXPECT_EQ(localizer->state().candidates_complete, !cut_short);
    const int adopted_at = StepUntilAdopted(run, *localizer);
    if (cut_short) {
      EXPECT_GT(adopted_at, 2) << "a lead among a set cut short decided";
    } else {
      EXPECT_EQ(adopted_at, 2) << "adopted once it led on the 3 frames a candidate is checked over";
    }
  }
}

// A global localization that failed only as too imprecise (a unique pose,
// its sigma over the OK bounds: a hall's far edges) is a candidate the
// tracker checks over the next frames; a plain failure is not.
TEST(GlobalLocalization, AnImpreciseUniqueAnswerIsCheckedOverFramesAndAdopted) {
  sim::RunOptions options;
  options.frames = 10;
  options.seed = 17;
  const SimulatedRun run("airlock", options);
  TrackerConfig config;
  config.relocalization.mode = "deferred";  // no search of its own: only the given answer
  for (const bool only_imprecise : {true, false}) {
    SCOPED_TRACE(only_imprecise ? "only imprecise" : "a plain failure");
    auto localizer = run.MakeLocalizer(config);
    localizer->ResetGlobal();
    RelocalizeResult answer;
    answer.status = RelocalizeStatus::kFailed;
    answer.only_imprecise = only_imprecise;
    answer.reason = "best hypothesis not good enough: uncertain";
    PoseHypothesis h;
    h.world_from_cam = run.Truth(0);
    h.score = h.support_px = 1000;
    answer.hypotheses = {h};
    answer.world_from_cam = h.world_from_cam;
    localizer->AcceptRelocalization(answer, localizer->state().steps);
    int adopted_at = -1;
    for (size_t i = 0; i < run.size(); ++i) {
      const StepResult r = localizer->Step(run.Image(i), run.OdometryOf(i), run.sequence().frames[i].timestamp);
      SCOPED_TRACE(Describe(r, i));
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(run.Right(r.world_from_cam, i)) << "a wrong pose reported OK";
      }
      if (r.status != TrackStatus::kLost && adopted_at < 0) {
        adopted_at = static_cast<int>(i);
        EXPECT_TRUE(run.Right(r.world_from_cam, i));
      }
    }
    if (only_imprecise) {
      EXPECT_GE(adopted_at, 2);  // checked over frames first (3 before adoption)
      EXPECT_LE(adopted_at, 4);
    } else {
      EXPECT_EQ(adopted_at, -1) << "a plain failure was taken for a pose";
    }
  }
}

TEST(IntegrityText, SaysWhatDecidedAndLeavesOutWhatDoesNotApply) {
  IntegrityFigures f;
  EXPECT_EQ(IntegrityText(f), "");
  f.innovation_sigma = 2.2;
  f.innovation_gate = 4.1;
  f.from_odometry = true;
  f.coverage = 0.79;
  f.fused = true;
  EXPECT_EQ(IntegrityText(f), "odometry 2.2/4.1 sigma  cover 79%  fused");
  f.rival_ratio = 0.9;
  f.rival_distance_m = 0.9;
  f.fused = false;
  EXPECT_EQ(IntegrityText(f), "odometry 2.2/4.1 sigma  rival 90% 0.90 m away  cover 79%  refused");
  EXPECT_EQ(LastTrustedText(12, 6.0), "showing the last trusted pose, 12 frames (6.0 s) old");
}

}  // namespace
}  // namespace ulysse
