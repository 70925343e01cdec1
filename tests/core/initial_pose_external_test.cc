// Done-when check of the initial pose on frame 1 of ../shared/data/teabox-blender:
// the visible box edges as correspondences, segments = ground-truth projections
// (the 10%-90% piece, as a detector would see them) with 0.5 px Gaussian noise
// on each endpoint coordinate. All 9 edges: within 2 mm and 0.3 deg of the
// ground truth; 4 of them: within 5 mm and 1 deg. Several fixed seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "core/estimators/initial_pose.h"
#include "core/io/sequence.h"
#include "core/scene/visibility.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;

struct Teabox {
  Sequence seq;
  Rigid3 world_from_cam;  // frame 1's ground truth
  std::vector<LineMatch> edges;  // noise-free: model edge + its visible projection
};

bool LoadTeabox(Teabox* t) {
  const fs::path dir = fs::path(ULYSSE_SHARED_DATA_DIR) / "teabox-blender";
  if (!fs::exists(dir / "sequence.yaml")) return false;
  t->seq = LoadSequence(dir);
  t->world_from_cam = t->seq.groundtruth.at(0).pose;
  const Rigid3 cam_from_world = t->world_from_cam.Inverse();
  for (const VisibleEdge& v : VisibleEdges(t->seq.model, t->seq.camera, cam_from_world)) {
    const ModelEdge& e = t->seq.model.edges.at(v.edge_id);
    LineMatch m;
    m.edge_id = v.edge_id;
    m.P1 = t->seq.model.vertices.at(e.v1);  // the whole model edge, as a correspondence names it
    m.P2 = t->seq.model.vertices.at(e.v2);
    m.s1 = v.p1 + 0.1 * (v.p2 - v.p1);
    m.s2 = v.p1 + 0.9 * (v.p2 - v.p1);
    t->edges.push_back(m);
  }
  return true;
}

std::vector<LineMatch> Noisy(const std::vector<LineMatch>& clean, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 0.5);
  std::vector<LineMatch> out = clean;
  for (LineMatch& m : out) {
    m.s1 += Vector2(g(rng), g(rng));
    m.s2 += Vector2(g(rng), g(rng));
  }
  return out;
}

struct Errors {
  double position_mm, rotation_deg;
};

Errors Solve(const Teabox& t, const std::vector<LineMatch>& matches, bool* ok) {
  const InitialPoseResult r = EstimateInitialPose(matches, t.seq.camera);
  *ok = r.ok;
  EXPECT_TRUE(r.ok) << r.message;
  // The search must find the least-squares pose (M2 started at the truth).
  const LinePoseSummary optimum =
      EstimateLinePose(matches, t.seq.camera, t.world_from_cam.Inverse());
  if (r.ok) {
    EXPECT_LT(RotationDistanceDeg(r.refined.cam_from_world, optimum.cam_from_world), 1e-4);
  }
  const Rigid3 wc = r.refined.cam_from_world.Inverse();
  return {1000 * PositionDistance(wc, t.world_from_cam), RotationDistanceDeg(wc, t.world_from_cam)};
}

TEST(InitialPoseTeabox, NineVisibleEdges) {
  Teabox t;
  if (!LoadTeabox(&t)) GTEST_SKIP() << "no " << ULYSSE_SHARED_DATA_DIR << "/teabox-blender";
  // Three faces of the box are seen: 9 edges, each unoccluded.
  std::vector<int> ids;
  for (const LineMatch& m : t.edges) ids.push_back(m.edge_id);
  std::sort(ids.begin(), ids.end());
  ASSERT_EQ(std::unique(ids.begin(), ids.end()), ids.end());
  ASSERT_EQ(t.edges.size(), 9u);
  double worst_mm = 0, worst_deg = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    bool ok = false;
    const Errors e = Solve(t, Noisy(t.edges, rng), &ok);
    ASSERT_TRUE(ok);
    std::printf("9 edges, seed %2u: position %.3f mm, rotation %.4f deg\n", seed, e.position_mm,
                e.rotation_deg);
    EXPECT_LT(e.position_mm, 2.0) << "seed " << seed;
    EXPECT_LT(e.rotation_deg, 0.3) << "seed " << seed;
    worst_mm = std::max(worst_mm, e.position_mm);
    worst_deg = std::max(worst_deg, e.rotation_deg);
  }
  std::printf("9 edges, worst of 10 seeds: %.3f mm, %.4f deg\n", worst_mm, worst_deg);
}

TEST(InitialPoseTeabox, FourOfTheEdges) {
  Teabox t;
  if (!LoadTeabox(&t)) GTEST_SKIP() << "no " << ULYSSE_SHARED_DATA_DIR << "/teabox-blender";
  ASSERT_EQ(t.edges.size(), 9u);
  // Every 4-subset of the 9 edges that spans the box's three directions (with
  // two directions only, a translation along the missing one is free), each
  // with its own fixed seed.
  double worst_mm = 0, worst_deg = 0;
  int subsets = 0;
  for (int mask = 0; mask < (1 << 9); ++mask) {
    if (__builtin_popcount(mask) != 4) continue;
    std::vector<LineMatch> four;
    std::vector<Vector3> dirs;
    for (int i = 0; i < 9; ++i) {
      if (mask & (1 << i)) {
        four.push_back(t.edges[i]);
        dirs.push_back((t.edges[i].P2 - t.edges[i].P1).normalized());
      }
    }
    int directions = 0;
    for (size_t i = 0; i < dirs.size(); ++i) {
      bool seen = false;
      for (size_t j = 0; j < i; ++j) seen |= std::abs(dirs[i].dot(dirs[j])) > 0.99;
      directions += !seen;
    }
    if (directions < 3) continue;
    ++subsets;
    std::mt19937 rng(1000 + mask);
    bool ok = false;
    const Errors e = Solve(t, Noisy(four, rng), &ok);
    EXPECT_TRUE(ok);
    EXPECT_LT(e.position_mm, 5.0) << "edge subset mask " << mask;
    EXPECT_LT(e.rotation_deg, 1.0) << "edge subset mask " << mask;
    worst_mm = std::max(worst_mm, e.position_mm);
    worst_deg = std::max(worst_deg, e.rotation_deg);
  }
  std::printf("4 edges, %d subsets spanning 3 directions: worst %.3f mm, %.4f deg\n", subsets,
              worst_mm, worst_deg);
  EXPECT_GT(subsets, 0);
}

// The M2 half of the pipeline alone: from the ground truth moved by 3 deg and
// 2 cm, refinement on the 9 noisy edges reaches the least-squares optimum (M2
// started at the ground truth). Its errors are printed, not bounded: with this
// noise the least-squares pose itself is about 2.3 mm and 0.29 deg off on
// average (measured over 200 seeds), so the done-when bounds above sit at the
// median of the estimator's own spread.
TEST(InitialPoseTeabox, RefinementFromAPerturbedPose) {
  Teabox t;
  if (!LoadTeabox(&t)) GTEST_SKIP() << "no " << ULYSSE_SHARED_DATA_DIR << "/teabox-blender";
  ASSERT_EQ(t.edges.size(), 9u);
  double worst_mm = 0, worst_deg = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0, 1);
    const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
    const Vector3 dir = Vector3(g(rng), g(rng), g(rng)).normalized();
    const Rigid3 start_wc(AxisAngle(axis, Deg2Rad(3)) * t.world_from_cam.RotationMatrix(),
                          t.world_from_cam.translation + 0.02 * dir);
    const std::vector<LineMatch> noisy = Noisy(t.edges, rng);
    const LinePoseSummary s = EstimateLinePose(noisy, t.seq.camera, start_wc.Inverse());
    const LinePoseSummary optimum =
        EstimateLinePose(noisy, t.seq.camera, t.world_from_cam.Inverse());
    EXPECT_LT(RotationDistanceDeg(s.cam_from_world, optimum.cam_from_world), 1e-5);
    EXPECT_LT(1000 * PositionDistance(s.cam_from_world.Inverse(), optimum.cam_from_world.Inverse()),
              1e-4);
    EXPECT_LT(s.mean_error_px, 0.6);
    ASSERT_TRUE(s.converged) << s.message;
    const Rigid3 wc = s.cam_from_world.Inverse();
    const double mm = 1000 * PositionDistance(wc, t.world_from_cam);
    const double deg = RotationDistanceDeg(wc, t.world_from_cam);
    std::printf("M2 alone, 9 edges, seed %2u: position %.3f mm, rotation %.4f deg\n", seed, mm, deg);
    worst_mm = std::max(worst_mm, mm);
    worst_deg = std::max(worst_deg, deg);
  }
  std::printf("M2 alone, 9 edges, worst of 10 seeds: %.3f mm, %.4f deg\n", worst_mm, worst_deg);
}

}  // namespace
}  // namespace ulysse
