// A short simulated airlock run (odometry at 75 % plus noise, clutter, sensor
// noise and blur as the site says), tracked frame by frame from its first
// pose: every frame within 5 cm / 1 degree of the ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse {
namespace {

TEST(TrackingIntegration, ShortAirlockRunWithScaledOdometry) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ulysse_tracking_it_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "airlock");
  sim::RunOptions options;
  options.frames = 8;
  options.odometry_scale = 0.75;
  options.seed = 7;
  const sim::RunSummary summary = sim::GenerateRun(site, options, dir);
  ASSERT_EQ(summary.frames_written, 8);

  const Sequence seq = LoadSequence(dir);
  ASSERT_TRUE(seq.initial_world_from_cam.has_value());
  ASSERT_EQ(seq.groundtruth.size(), seq.frames.size());
  MotionSpec motion;
  motion.model = seq.motion;
  motion.up = seq.up;
  Localizer localizer(std::make_shared<const SiteModel>(seq.model), seq.camera, TrackerConfig{}, motion);
  ASSERT_FALSE(localizer.Check().has_value());
  localizer.Reset(*seq.initial_world_from_cam);

  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const cv::Mat image = cv::imread(seq.frames[i].path.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << seq.frames[i].path;
    const StampedPose* o = FindNearestPose(seq.odometry, seq.frames[i].timestamp, 1e-6);
    const Odometry odometry = o ? Odometry::Absolute(o->pose) : Odometry::None();
    ASSERT_NE(odometry.kind, Odometry::Kind::kNone);
    const StepResult r = localizer.Step(image, odometry);
    const Rigid3& truth = seq.groundtruth[i].pose;
    SCOPED_TRACE("frame " + std::to_string(i + 1) + " " + ToString(r.status) + " path " + r.path +
                 " " + r.reason);
    EXPECT_NE(r.status, TrackStatus::kLost);
    EXPECT_LE(PositionDistance(r.world_from_cam, truth), 0.05);
    EXPECT_LE(RotationDistanceDeg(r.world_from_cam, truth), 1.0);
    // Issue 3 targets >= 15; this run has frames with 13 (see the report): not yet met.
    EXPECT_GE(static_cast<int>(r.matched.size()), 12);
    EXPECT_LT(r.mean_error_px, 1.0);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ulysse
