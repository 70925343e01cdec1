#pragma once
// A run rendered by the simulator into a scratch directory (removed with the
// object) and loaded back, with per-frame access for tests that step a
// Localizer through it.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "core/tracking/relocalizer.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace ulysse::testing {

// One line of a step for a failed expectation: frame (1-based), status, path, reason.
inline std::string Describe(const StepResult& r, size_t i) {
  return "frame " + std::to_string(i + 1) + " " + ToString(r.status) + " path " + r.path + ": " + r.reason;
}

class SimulatedRun {
 public:
  // `site`: a built-in site name (data/sites/<site>), or a site directory's
  // absolute path.
  SimulatedRun(const std::string& site, const sim::RunOptions& options) {
    static std::atomic<int> counter{0};
    const std::filesystem::path given(site);
    const std::filesystem::path site_dir =
        given.is_absolute() ? given : std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / site;
    dir_ = std::filesystem::temp_directory_path() / ("ulysse_run_" + site_dir.filename().string() + "_" +
                                                     std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(dir_);
    summary_ = sim::GenerateRun(sim::LoadSite(site_dir), options, dir_);
    sequence_ = LoadSequence(dir_);
  }
  ~SimulatedRun() { std::filesystem::remove_all(dir_); }
  SimulatedRun(const SimulatedRun&) = delete;
  SimulatedRun& operator=(const SimulatedRun&) = delete;

  const Sequence& sequence() const { return sequence_; }
  const sim::RunSummary& summary() const { return summary_; }
  const std::filesystem::path& dir() const { return dir_; }
  size_t size() const { return sequence_.frames.size(); }

  cv::Mat Image(size_t i) const { return cv::imread(sequence_.frames[i].path.string(), cv::IMREAD_GRAYSCALE); }
  const Rigid3& Truth(size_t i) const { return sequence_.groundtruth[i].pose; }
  // The frame's absolute odometry (None when the run has none).
  Odometry OdometryOf(size_t i) const {
    const StampedPose* o = FindNearestPose(sequence_.odometry, sequence_.frames[i].timestamp, 1e-6);
    return o ? Odometry::Absolute(o->pose) : Odometry::None();
  }
  MotionSpec Motion() const {
    MotionSpec motion;
    motion.model = sequence_.motion;
    motion.up = sequence_.up;  // the odometry is the camera's: no mount here
    return motion;
  }
  // As `ulysse track` makes it: the camera level from the manifest's mount.
  std::unique_ptr<Localizer> MakeLocalizer(const TrackerConfig& config = {}) const {
    auto localizer = std::make_unique<Localizer>(std::make_shared<const SiteModel>(sequence_.model),
                                                 sequence_.camera, config, Motion());
    if (const std::optional<CameraLevel> level = CameraLevelOfSequence(sequence_)) localizer->SetCameraLevel(*level);
    return localizer;
  }
  // Tracks every frame from the initial pose, with its odometry, as `ulysse
  // track --init pose` does; visit(frame index, result) after each step.
  // Returns the localizer, in its state after the last frame.
  template <typename Visit>
  std::unique_ptr<Localizer> Track(const TrackerConfig& config, Visit visit) const {
    auto localizer = MakeLocalizer(config);
    localizer->Reset(sequence_.initial_world_from_cam.value());
    for (size_t i = 0; i < size(); ++i) visit(i, localizer->Step(Image(i), OdometryOf(i), sequence_.frames[i].timestamp));
    return localizer;
  }
  // The same from no pose at all (`ulysse track --init global`), over the
  // first `frames` frames (all: 0).
  template <typename Visit>
  std::unique_ptr<Localizer> TrackFromNothing(const TrackerConfig& config, size_t frames, Visit visit) const {
    auto localizer = MakeLocalizer(config);
    localizer->ResetGlobal();
    const size_t n = frames == 0 ? size() : std::min(frames, size());
    for (size_t i = 0; i < n; ++i) visit(i, localizer->Step(Image(i), OdometryOf(i), sequence_.frames[i].timestamp));
    return localizer;
  }
  // Tracks as Track does and counts the frames right and not LOST; an OK
  // frame that is not right fails the calling test. visit as Track's.
  template <typename Visit>
  int RightFrames(const TrackerConfig& config, Visit visit) const {
    int right = 0;
    Track(config, [&](size_t i, const StepResult& r) {
      SCOPED_TRACE(Describe(r, i));
      const bool is_right = r.status != TrackStatus::kLost && Right(r.world_from_cam, i);
      if (r.status == TrackStatus::kOk) {
        EXPECT_TRUE(is_right) << "a wrong pose reported OK";
      }
      right += is_right ? 1 : 0;
      visit(i, r);
    });
    return right;
  }
  int RightFrames(const TrackerConfig& config) const {
    return RightFrames(config, [](size_t, const StepResult&) {});
  }
  // Within 5 cm and 1 degree of the truth of frame i.
  bool Right(const Rigid3& world_from_cam, size_t i) const {
    return PositionDistance(world_from_cam, Truth(i)) <= 0.05 && RotationDistanceDeg(world_from_cam, Truth(i)) <= 1.0;
  }

 private:
  std::filesystem::path dir_;
  sim::RunSummary summary_;
  Sequence sequence_;
};

}  // namespace ulysse::testing
