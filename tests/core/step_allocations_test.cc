// Issue 12 §1: a steady-state Localizer::Step allocates no image-sized memory
// (its detection buffers are owned and reused), counted by replacing the
// global operator new/delete and hooking malloc (tests/support) on a
// simulated airlock run (640x480). The counts of small allocations are printed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/features/detection_scratch.h"
#include "core/features/detector.h"
#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "sim/run_generator.h"
#include "sim/site.h"
#include "tests/support/allocation_counter.h"

namespace ulysse {
namespace {

using testing::AllocationCounts;
using testing::CountAllocations;

struct Frame {
  cv::Mat gray;
  Odometry odometry;
};

class StepAllocations : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("ulysse_step_allocations_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    const sim::Site site = sim::LoadSite(std::filesystem::path(ULYSSE_DATA_DIR) / "sites" / "airlock");
    sim::RunOptions options;
    options.frames = 10;
    options.odometry_scale = 0.75;
    options.seed = 3;
    ASSERT_EQ(sim::GenerateRun(site, options, *dir_).frames_written, 10);
    seq_ = new Sequence(LoadSequence(*dir_));
    ASSERT_TRUE(seq_->initial_world_from_cam.has_value());
    frames_ = new std::vector<Frame>;
    for (const FrameRef& ref : seq_->frames) {
      Frame f;
      f.gray = cv::imread(ref.path.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(f.gray.empty()) << ref.path;
      if (const StampedPose* o = FindNearestPose(seq_->odometry, ref.timestamp, 1e-6)) {
        f.odometry = Odometry::Absolute(o->pose);
      }
      frames_->push_back(f);
    }
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete frames_;
    delete seq_;
    delete dir_;
  }

  static std::filesystem::path* dir_;
  static Sequence* seq_;
  static std::vector<Frame>* frames_;
};
std::filesystem::path* StepAllocations::dir_ = nullptr;
Sequence* StepAllocations::seq_ = nullptr;
std::vector<Frame>* StepAllocations::frames_ = nullptr;

TEST_F(StepAllocations, TheCounterSeesOpenCvsImageBuffers) {
  // The instrument itself: one 640x480 gray Mat is one large allocation.
  CountAllocations counting;
  cv::Mat image(480, 640, CV_8UC1);
  const AllocationCounts n = counting.counts();
  EXPECT_EQ(n.large, 1);
  EXPECT_GE(n.largest, 640u * 480u);
}

TEST_F(StepAllocations, TheCounterSeesOperatorNew) {
  CountAllocations counting;
  auto block = std::make_unique<char[]>(1 << 20);
  std::vector<int> small(10);
  const AllocationCounts n = counting.counts();
  block[0] = 1;
  EXPECT_EQ(n.all, 2);
  EXPECT_EQ(n.large, 1);
  EXPECT_EQ(n.largest, size_t{1} << 20);
  EXPECT_EQ(n.bytes, (size_t{1} << 20) + 10 * sizeof(int));
}

TEST_F(StepAllocations, DetectionIntoAScratchAllocatesNoImageBufferAfterTheFirstImage) {
  std::string error;
  const auto detector = MakeDetector(TrackerConfig{}.detector, &error);
  ASSERT_TRUE(detector) << error;
  DetectionScratch scratch;
  std::vector<Segment> segments;
  detector->DetectInto(frames_->front().gray, &scratch, &segments);  // grows the buffers
  for (const Frame& f : *frames_) detector->DetectInto(f.gray, &scratch, &segments);
  for (size_t i = 0; i < frames_->size(); ++i) {
    CountAllocations counting;
    detector->DetectInto((*frames_)[i].gray, &scratch, &segments);
    const AllocationCounts n = counting.counts();
    EXPECT_EQ(n.large, 0) << "frame " << i << ": largest " << n.largest << " bytes";
    EXPECT_GT(segments.size(), 20u);
  }
  // Without a scratch of its own, each call allocates its images again.
  CountAllocations counting;
  const std::vector<Segment> fresh = detector->Detect(frames_->front().gray);
  EXPECT_GT(counting.counts().large, 0);
  detector->DetectInto(frames_->front().gray, &scratch, &segments);
  ASSERT_EQ(fresh.size(), segments.size());  // the same segments either way
  for (size_t i = 0; i < fresh.size(); ++i) {
    EXPECT_EQ(fresh[i].p1, segments[i].p1);
    EXPECT_EQ(fresh[i].p2, segments[i].p2);
    EXPECT_EQ(fresh[i].gradient_angle, segments[i].gradient_angle);
  }
}

TEST_F(StepAllocations, ASteadyStateStepAllocatesNoImageSizedMemory) {
  MotionSpec motion;
  motion.model = seq_->motion;
  motion.up = seq_->up;
  Localizer localizer(std::make_shared<const SiteModel>(seq_->model), seq_->camera, TrackerConfig{}, motion);
  ASSERT_FALSE(localizer.Check().has_value());
  localizer.Reset(*seq_->initial_world_from_cam);
  // The first pass tracks the run and lets every buffer grow to its size;
  // the second replays each step from the state it had then.
  std::vector<LocalizerState> before;
  for (const Frame& f : *frames_) {
    before.push_back(localizer.state());
    const StepResult r = localizer.Step(f.gray, f.odometry);
    ASSERT_NE(r.status, TrackStatus::kLost) << r.reason;
  }
  long small = 0;
  size_t bytes = 0, largest = 0;
  for (size_t i = 1; i < frames_->size(); ++i) {
    localizer.Restore(before[i]);
    CountAllocations counting;
    const StepResult r = localizer.Step((*frames_)[i].gray, (*frames_)[i].odometry);
    const AllocationCounts n = counting.counts();
    EXPECT_NE(r.status, TrackStatus::kLost) << r.reason;
    EXPECT_EQ(n.large, 0) << "step " << i << " (" << r.path << "): " << n.large << " allocations over "
                          << testing::kLargeAllocationBytes << " bytes, the largest " << n.largest;
    small += n.all;
    bytes += n.bytes;
    largest = std::max(largest, n.largest);
  }
  const double steps = static_cast<double>(frames_->size() - 1);
  std::printf("steady-state Step (%zu steps): %.0f allocations and %.0f bytes a step, the largest %zu bytes "
              "(image-sized: over %zu)\n",
              frames_->size() - 1, small / steps, bytes / steps, largest, testing::kLargeAllocationBytes);
  EXPECT_LT(largest, testing::kLargeAllocationBytes);
}

}  // namespace
}  // namespace ulysse
