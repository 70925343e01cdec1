// The initial pose: M1 on triplets, the paper's filters, the least M2 error
// over all correspondences, M2 refinement. Synthetic problems.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "core/estimators/initial_pose.h"
#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

double CentreErr(const Rigid3& cam_from_world_a, const Rigid3& cam_from_world_b) {
  return PositionDistance(cam_from_world_a.Inverse(), cam_from_world_b.Inverse());
}

SyntheticLineProblem MakeProblem(std::mt19937& rng, int n, double noise) {
  SyntheticLineOptions o;
  o.num_lines = n;
  o.pixel_noise = noise;
  o.min_direction_angle_deg = 10;
  return MakeSyntheticLineProblem(rng, o);
}

TEST(InitialPose, ExactWithoutNoise) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    const SyntheticLineProblem p = MakeProblem(rng, 8, 0.0);
    const InitialPoseResult r = EstimateInitialPose(p.matches, p.camera);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.candidates.size() > 0, true);
    EXPECT_LT(RotationDistanceDeg(r.refined.cam_from_world, p.cam_from_world), 1e-5) << r.message;
    EXPECT_LT(CentreErr(r.refined.cam_from_world, p.cam_from_world), 1e-6);
    EXPECT_LT(r.candidates[r.chosen].mean_error_px, 1e-4);
  }
}

TEST(InitialPose, NoisyCorrespondencesGiveThePose) {
  std::mt19937 rng(2);
  for (int n : {4, 6, 10}) {
    int good = 0;
    const int trials = 20;
    for (int trial = 0; trial < trials; ++trial) {
      const SyntheticLineProblem p = MakeProblem(rng, n, 1.0);
      const InitialPoseResult r = EstimateInitialPose(p.matches, p.camera);
      ASSERT_TRUE(r.ok) << r.message;
      // The chosen candidate has the least error of all.
      for (const InitialPoseCandidate& c : r.candidates) {
        EXPECT_GE(c.mean_error_px, r.candidates[r.chosen].mean_error_px);
        EXPECT_LT(c.triplet[0], c.triplet[1]);
        EXPECT_LT(c.triplet[1], c.triplet[2]);
        EXPECT_LT(c.triplet[2], n);
      }
      // Refinement lowers the least-squares cost. (Not always the mean
      // absolute error: the best of many M1 candidates can beat the
      // least-squares pose on that criterion by a few percent.)
      EXPECT_LE(r.refined.final_cost, r.refined.initial_cost);
      EXPECT_LT(r.refined.mean_error_px, 1.5);
      // The right answer is the least-squares pose itself (noise limits the
      // accuracy, not the search): M2 started at the truth.
      const LinePoseSummary from_truth = EstimateLinePose(p.matches, p.camera, p.cam_from_world);
      good += RotationDistanceDeg(r.refined.cam_from_world, from_truth.cam_from_world) < 1e-4 &&
              CentreErr(r.refined.cam_from_world, from_truth.cam_from_world) < 1e-5;
      EXPECT_LT(RotationDistanceDeg(r.refined.cam_from_world, p.cam_from_world), 5.0);
    }
    // With 4 noisy lines a wrong pose can fit nearly as well (the paper's
    // ambiguity); with more lines it does not happen.
    if (n == 4) {
      EXPECT_GE(good, trials * 8 / 10) << "n=" << n;
    } else {
      EXPECT_EQ(good, trials) << "n=" << n;
    }
  }
}

TEST(InitialPose, ThreeCorrespondencesFitExactly) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const SyntheticLineProblem p = MakeProblem(rng, 3, 0.5);
    const InitialPoseResult r = EstimateInitialPose(p.matches, p.camera);
    if (!r.ok) {  // every M1 solution may fail the filters: say so
      EXPECT_FALSE(r.message.empty());
      continue;
    }
    EXPECT_EQ(r.candidates[r.chosen].triplet, (std::array<int, 3>{0, 1, 2}));
    EXPECT_LT(r.refined.mean_error_px, 1e-3);  // 3 lines, 6 DOF: an exact fit
  }
}

TEST(InitialPose, TripletBudgetIsDeterministicAndSpread) {
  std::mt19937 rng(4);
  const SyntheticLineProblem p = MakeProblem(rng, 12, 0.5);  // 220 triplets
  InitialPoseOptions o;
  o.max_triplets = 15;
  const InitialPoseResult a = EstimateInitialPose(p.matches, p.camera, o);
  const InitialPoseResult b = EstimateInitialPose(p.matches, p.camera, o);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  std::set<std::array<int, 3>> triplets;
  int max_first = 0;
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].triplet, b.candidates[i].triplet);
    EXPECT_EQ(a.candidates[i].mean_error_px, b.candidates[i].mean_error_px);
    triplets.insert(a.candidates[i].triplet);
    max_first = std::max(max_first, a.candidates[i].triplet[0]);
  }
  EXPECT_LE(triplets.size(), 15u);
  EXPECT_GE(max_first, 3);  // not only the first triplets of the order
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_NE(a.message.find("15 of 220 triplets"), std::string::npos) << a.message;
}

TEST(InitialPose, BadInputsSayWhy) {
  std::mt19937 rng(5);
  const SyntheticLineProblem p = MakeProblem(rng, 5, 0.5);
  InitialPoseResult r;
  EXPECT_NO_THROW(r = EstimateInitialPose({p.matches[0], p.matches[1]}, p.camera));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("at least 3"), std::string::npos) << r.message;
  std::vector<LineMatch> m = p.matches;
  m[1].s2.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(r = EstimateInitialPose(m, p.camera));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  // Segments that no pose can overlap (all in one tiny spot far from where
  // any edge of a filtered pose lands) leave no candidate, or a refused one.
  Camera bad = p.camera;
  bad.width = 0;
  EXPECT_NO_THROW(r = EstimateInitialPose(p.matches, bad));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace ulysse
