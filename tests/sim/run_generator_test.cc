// Synthetic runs read back with LoadSequence: frames, ground truth, odometry
// scaled by the factor, dropped frames, first-frame correspondences.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "sim/planar_path.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse::sim {
namespace {

namespace fs = std::filesystem;

fs::path SitesDir() { return fs::path(ULYSSE_DATA_DIR) / "sites"; }

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::path(ULYSSE_BINARY_DIR) / "test_tmp" / "sim" / name;
  fs::remove_all(dir);
  return dir;
}

RunOptions Quick(int frames) {
  RunOptions o;
  o.frames = frames;
  o.odometry_noise_m = 0;
  o.odometry_noise_deg = 0;
  return o;
}

double YawOf(const Rigid3& relative) {
  return Rad2Deg(Eigen::AngleAxisd(relative.rotation).angle());
}

TEST(RunGenerator, WritesASequenceThatLoadsBack) {
  const Site site = LoadSite(FindSite("airlock", {SitesDir()}));
  const fs::path out = TempDir("airlock5");
  const RunSummary summary = GenerateRun(site, Quick(5), out);
  EXPECT_EQ(summary.frames_written, 5);
  EXPECT_GE(summary.model_edges, 40);
  EXPECT_LE(summary.model_edges, 120);
  EXPECT_GE(summary.visible_edges_min, 15) << summary.Brief();

  const Sequence seq = LoadSequence(out);
  ASSERT_EQ(seq.frames.size(), 5u);
  ASSERT_EQ(seq.groundtruth.size(), 5u);
  ASSERT_EQ(seq.odometry.size(), 5u);
  EXPECT_EQ(seq.motion, MotionModel::kPlanar);
  EXPECT_NEAR(seq.up.y(), 1.0, 1e-12);
  EXPECT_EQ(seq.camera.width, 640);
  EXPECT_EQ(seq.model.edges.size(), static_cast<size_t>(summary.model_edges));
  for (const FrameRef& f : seq.frames) EXPECT_TRUE(fs::is_regular_file(f.path)) << f.path;
  ASSERT_TRUE(seq.initial_world_from_cam.has_value());
  EXPECT_LT(PositionDistance(*seq.initial_world_from_cam, seq.groundtruth[0].pose), 1e-6);
  // Ground truth: the camera at the mount height, moving on the floor.
  for (const StampedPose& p : seq.groundtruth) EXPECT_NEAR(p.pose.translation.y(), site.mount.height_m, 1e-9);
}

TEST(RunGenerator, OdometryIsTheTrueMotionScaled) {
  const Site site = LoadSite(SitesDir() / "airlock");
  const fs::path out = TempDir("odometry");
  RunOptions options = Quick(8);
  options.odometry_scale = 0.75;
  GenerateRun(site, options, out);
  const Sequence seq = LoadSequence(out);
  ASSERT_EQ(seq.odometry.size(), 8u);
  int turning = 0;
  for (size_t k = 1; k < seq.odometry.size(); ++k) {
    const Rigid3 truth = seq.groundtruth[k - 1].pose.Inverse() * seq.groundtruth[k].pose;
    const Rigid3 odo = seq.odometry[k - 1].pose.Inverse() * seq.odometry[k].pose;
    ASSERT_GT(truth.translation.norm(), 0.05);
    EXPECT_NEAR(odo.translation.norm() / truth.translation.norm(), 0.75, 1e-6);
    if (YawOf(truth) > 0.5) {
      ++turning;
      EXPECT_NEAR(YawOf(odo) / YawOf(truth), 0.75, 1e-6);
    }
    // Odometry stays on the floor of its own frame: the camera height holds.
    EXPECT_NEAR(seq.odometry[k].pose.translation.y(), site.mount.height_m, 1e-9);
  }
  EXPECT_GE(turning, 3) << "the path should turn";
  // The odometry frame is not the world frame.
  EXPECT_GT(PositionDistance(seq.odometry[0].pose, seq.groundtruth[0].pose), 0.1);
}

TEST(RunGenerator, HeadingHasItsOwnOdometryScale) {
  const std::vector<FloorPose> path = SamplePath({{0, 0, 0}, {0, -3, 30}}, 11, 0.2);
  const auto odo = SimulateOdometry(path, 0.75, 0.5, 0, 0, Rigid3(), 3);
  for (size_t k = 1; k < path.size(); ++k) {
    const Rigid3 truth = WorldFromBase(path[k - 1]).Inverse() * WorldFromBase(path[k]);
    const Rigid3 step = odo[k - 1].Inverse() * odo[k];
    EXPECT_NEAR(step.translation.norm() / truth.translation.norm(), 0.75, 1e-6);
    EXPECT_NEAR(YawOf(step) / YawOf(truth), 0.5, 1e-6);
  }
}

TEST(RunGenerator, KidnapMovesTheCameraButNotTheOdometry) {
  EXPECT_EQ(KidnappedPositions(6, {{2, 10}}), (std::vector<int>{0, 1, 9, 10, 11, 12}));
  EXPECT_EQ(KidnappedPositions(6, {{2, 10}, {4, 1}}), (std::vector<int>{0, 1, 9, 10, 0, 1}));
  EXPECT_THROW(KidnappedPositions(6, {{6, 1}}), Error);
  EXPECT_THROW(KidnappedPositions(6, {{3, 1}, {2, 1}}), Error);
  EXPECT_THROW(KidnappedPositions(6, {{3, 0}}), Error);

  const Site site = LoadSite(SitesDir() / "airlock");
  const fs::path plain_dir = TempDir("kidnap_plain"), kidnap_dir = TempDir("kidnap");
  RunOptions options = Quick(8);
  options.noise_sigma = 0;
  GenerateRun(site, options, plain_dir);
  RunOptions carried = options;
  carried.kidnaps = {{3, 20}};
  GenerateRun(site, carried, kidnap_dir);
  const Sequence plain = LoadSequence(plain_dir), kidnapped = LoadSequence(kidnap_dir);
  ASSERT_EQ(kidnapped.groundtruth.size(), 8u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(PositionDistance(kidnapped.groundtruth[k].pose, plain.groundtruth[k].pose), 1e-9);
  }
  // After frame 3 the camera is at path position 20 (frame 20 of a longer run).
  RunOptions longer = options;
  longer.frames = 24;
  const fs::path long_dir = TempDir("kidnap_long");
  GenerateRun(site, longer, long_dir);
  const Sequence reference = LoadSequence(long_dir);
  for (int k = 3; k < 8; ++k) {
    EXPECT_LT(PositionDistance(kidnapped.groundtruth[k].pose, reference.groundtruth[19 + k - 3].pose), 1e-9);
  }
  EXPECT_GT(PositionDistance(kidnapped.groundtruth[3].pose, plain.groundtruth[3].pose), 0.5);
  // The odometry does not see the carry: across it, the step the robot
  // would have driven; after it, the steps it drives from its new place.
  auto step = [](const Sequence& s, size_t k) { return s.odometry[k - 1].pose.Inverse() * s.odometry[k].pose; };
  for (size_t k = 1; k <= 3; ++k) {
    EXPECT_LT(PositionDistance(step(kidnapped, k), step(plain, k)), 1e-9) << k;
    EXPECT_LT(RotationDistanceDeg(step(kidnapped, k), step(plain, k)), 1e-6) << k;
  }
  for (size_t k = 4; k < 8; ++k) {
    EXPECT_LT(PositionDistance(step(kidnapped, k), step(reference, 19 + k - 3)), 1e-9) << k;
    EXPECT_LT(RotationDistanceDeg(step(kidnapped, k), step(reference, 19 + k - 3)), 1e-6) << k;
  }
  // The camera mount is in the manifest.
  ASSERT_TRUE(kidnapped.robot_from_cam.has_value());
  EXPECT_NEAR(kidnapped.robot_from_cam->translation.y(), site.mount.height_m, 1e-9);
}

TEST(RunGenerator, OdometryNoiseIsPerStep) {
  const std::vector<FloorPose> path = SamplePath({{0, 0, 0}, {0, -3, 10}}, 11, 0.2);
  const auto exact = SimulateOdometry(path, 1.0, 1.0, 0, 0, Rigid3(), 3);
  const auto noisy = SimulateOdometry(path, 1.0, 1.0, 0.01, 0.5, Rigid3(), 3);
  ASSERT_EQ(exact.size(), 11u);
  for (size_t k = 0; k < path.size(); ++k) {
    EXPECT_LT(PositionDistance(exact[k], WorldFromBase(path[k])), 1e-9) << "scale 1 without noise is the truth";
  }
  EXPECT_GT(PositionDistance(noisy.back(), exact.back()), 1e-4);
  EXPECT_LT(PositionDistance(noisy.back(), exact.back()), 0.2);
}

TEST(RunGenerator, DroppedFramesLeaveGapsInTheTimestamps) {
  const Site site = LoadSite(SitesDir() / "airlock");
  const fs::path out = TempDir("drop");
  RunOptions options = Quick(10);
  options.drop_fraction = 0.3;
  options.noise_sigma = 0;
  const RunSummary summary = GenerateRun(site, options, out);
  EXPECT_EQ(summary.frames_dropped, 3);
  const Sequence seq = LoadSequence(out);
  ASSERT_EQ(seq.frames.size(), 7u);
  EXPECT_EQ(seq.groundtruth.size(), 7u);
  EXPECT_EQ(seq.odometry.size(), 10u) << "odometry keeps every step";
  EXPECT_NEAR(seq.frames[0].timestamp, 0.0, 1e-9) << "the first frame is never dropped";
  int gaps = 0;
  for (size_t k = 1; k < seq.frames.size(); ++k) {
    const double dt = seq.frames[k].timestamp - seq.frames[k - 1].timestamp;
    EXPECT_GT(dt, 0.4);
    if (dt > 1.5 * site.frame_period_s) ++gaps;
  }
  EXPECT_GE(gaps, 1);
}

TEST(RunGenerator, InitialCorrespondencesLieOnTheirProjectedEdges) {
  const Site site = LoadSite(SitesDir() / "airlock");
  const fs::path out = TempDir("init");
  GenerateRun(site, Quick(1), out);
  const Sequence seq = LoadSequence(out);
  ASSERT_GE(seq.initial_correspondences.size(), 6u);
  ASSERT_LE(seq.initial_correspondences.size(), 10u);
  const Rigid3 cam_from_world = seq.groundtruth[0].pose.Inverse();
  for (const Correspondence& c : seq.initial_correspondences) {
    ASSERT_TRUE(seq.model.EdgeByPoints(c.point_i, c.point_j).has_value());
    const Vector2 a = seq.camera.ProjectIdeal(cam_from_world * seq.model.vertices[c.point_i]);
    const Vector2 b = seq.camera.ProjectIdeal(cam_from_world * seq.model.vertices[c.point_j]);
    const Vector2 n = Vector2(-(b - a).y(), (b - a).x()).normalized();
    for (const Vector2& s : {c.s1, c.s2}) {
      EXPECT_TRUE(seq.camera.InImage(s));
      // The segment is in the distorted image: undistorted, it is on the edge's line.
      EXPECT_LT(std::abs(n.dot(seq.camera.Undistort(s) - a)), 2.5);
    }
    EXPECT_GT((c.s2 - c.s1).norm(), 45.0);
  }
}

TEST(RunGenerator, CorridorRunsToo) {
  const Site site = LoadSite(SitesDir() / "corridor");
  const fs::path out = TempDir("corridor");
  RunOptions options = Quick(3);
  options.distortion = std::array<double, 5>{0, 0, 0, 0, 0};
  const RunSummary summary = GenerateRun(site, options, out);
  EXPECT_EQ(summary.frames_written, 3);
  EXPECT_GE(summary.visible_edges_min, 15) << summary.Brief();
  const Sequence seq = LoadSequence(out);
  EXPECT_FALSE(seq.camera.HasDistortion());
  EXPECT_GE(seq.initial_correspondences.size(), 6u);
}

TEST(RunGenerator, BadOptionsThrow) {
  const Site site = LoadSite(SitesDir() / "airlock");
  RunOptions options = Quick(0);
  EXPECT_THROW(GenerateRun(site, options, TempDir("bad")), Error);
  options = Quick(3);
  options.drop_fraction = 1.5;
  EXPECT_THROW(GenerateRun(site, options, TempDir("bad")), Error);
  EXPECT_THROW(FindSite("no_such_site", {SitesDir()}), Error);
}

TEST(PlanarPath, HeadingZeroLooksAlongMinusZAtTheMountHeight) {
  const Rigid3 pose = WorldFromCam(FloorPose{1, 2, 0}, CameraMount{1.3, 0});
  EXPECT_LT((pose.translation - Vector3(1, 1.3, 2)).norm(), 1e-12);
  EXPECT_LT((pose.rotation * Vector3::UnitZ() - Vector3(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((pose.rotation * Vector3::UnitY() - Vector3(0, -1, 0)).norm(), 1e-12);
  const Rigid3 turned = WorldFromCam(FloorPose{0, 0, 90}, CameraMount{1.2, 0});
  EXPECT_LT((turned.rotation * Vector3::UnitZ() - Vector3(1, 0, 0)).norm(), 1e-12);
  const Rigid3 tilted = WorldFromCam(FloorPose{0, 0, 0}, CameraMount{1.2, 10});
  EXPECT_NEAR((tilted.rotation * Vector3::UnitZ()).y(), -std::sin(Deg2Rad(10)), 1e-12);
}

TEST(PlanarPath, StepsAreEvenAndTheRobotReversesAtTheEnd) {
  const std::vector<FloorPose> path = SamplePath({{0, 0, 0}, {0, -1, 20}}, 8, 0.25);
  ASSERT_EQ(path.size(), 8u);
  EXPECT_NEAR(path[2].z, -0.5, 1e-12);
  EXPECT_NEAR(path[2].heading_deg, 10, 1e-12);
  EXPECT_NEAR(path[4].z, -1.0, 1e-12);
  EXPECT_NEAR(path[6].z, -0.5, 1e-12);
  EXPECT_THROW(SamplePath({}, 3, 0.1), Error);
  EXPECT_THROW(SamplePath({{0, 0, 0}, {0, -1, 0}}, 3, 0), Error);
}

}  // namespace
}  // namespace ulysse::sim
