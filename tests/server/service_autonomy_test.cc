// End to end over loopback (issue 10): a session created without a pose
// localizes itself from its first frames, and a robot carried elsewhere
// unseen is found again, while the server answers every frame. The global
// localizations run off the workers (RelocalizationQueue), so the robot
// streams at its own pace (10 Hz, standing still while the answers say
// `localizing`) until a frame adopts the result.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sim/run_generator.h"
#include "sim/site.h"
#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

class ServiceAutonomyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::RunOptions options;
    options.frames = 50;
    options.seed = 23;
    options.kidnaps = {{20, 44}};
    sim::GenerateRun(sim::LoadSite(std::string(ULYSSE_DATA_DIR) + "/sites/airlock"), options, dir_.path() / "run");
    seq_ = LoadSequence(dir_.path() / "run");
    server_ = std::make_unique<ServerProcess>(dir_.path() / "data", std::vector<std::string>{});
    ASSERT_TRUE(server_->Start());
    client_ = std::make_unique<Client>(server_->Options());
    v1::Model model;
    ASSERT_TRUE(client_->UploadModel(ModelRequestFromFile(seq_.model_path.string()), &model).ok());
    model_id_ = model.model_id();
  }
  void TearDown() override { EXPECT_EQ(server_->Stop(), 0) << server_->Log(); }

  TempDir dir_;
  Sequence seq_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> client_;
  std::string model_id_;
};

TEST_F(ServiceAutonomyTest, SessionWithoutAPoseFindsItselfAndRecoversFromAKidnap) {
  const v1::CreateSessionRequest request =
      cli::SessionRequestFromSequence(seq_, "robot-a", model_id_, cli::InitialPoseSource::kGlobal);
  ASSERT_EQ(request.initial_case(), v1::CreateSessionRequest::INITIAL_NOT_SET);
  ASSERT_TRUE(request.motion().has_robot_from_cam()) << "planar global localization needs the camera mount";
  v1::Session session;
  ASSERT_TRUE(client_->CreateSession(request, &session).ok());

  auto stream = client_->OpenRobotStream();
  int first_right = -1, back_after_kidnap = -1, wrong_ok = 0, localizing_answers = 0, ok = 0;
  for (size_t i = 0; i < seq_.frames.size(); ++i) {
    const auto sent = std::chrono::steady_clock::now();
    v1::Image image;
    image.set_encoded(ReadFileBytes(seq_.frames[i].path.string()));
    ASSERT_TRUE(stream->Send(cli::FrameFromSequence(seq_, i, static_cast<int64_t>(i), "robot-a", image)));
    v1::Localization r;
    ASSERT_TRUE(stream->Next(&r, std::chrono::seconds(30))) << "frame " << i + 1 << " unanswered";
    ASSERT_FALSE(r.has_error()) << r.error().message();
    SCOPED_TRACE("frame " + std::to_string(i + 1) + " " + v1::TrackStatus_Name(r.status()) + ": " + r.reason());
    const StampedPose* truth = TruthAt(seq_, seq_.frames[i].timestamp);
    ASSERT_NE(truth, nullptr);
    const Rigid3 pose = FromPose(r.world_from_cam());
    const bool right = PositionDistance(pose, truth->pose) <= 0.05 && RotationDistanceDeg(pose, truth->pose) <= 1.0;
    localizing_answers += r.localizing();
    if (r.status() == v1::TRACK_STATUS_OK) {
      EXPECT_TRUE(right) << "a wrong pose reported OK";
      wrong_ok += !right;
      EXPECT_TRUE(r.integrity().fused());
      EXPECT_TRUE(r.integrity().has_coverage());
    }
    if (i == 0) {
      EXPECT_NE(r.status(), v1::TRACK_STATUS_OK);
      EXPECT_TRUE(r.localizing()) << "the first frame of a session without a pose starts a localization";
    }
    // Right: a pose reported (not LOST) within the bound; OK or DEGRADED.
    const bool tracked_right = r.status() != v1::TRACK_STATUS_LOST && right;
    ok += r.status() == v1::TRACK_STATUS_OK;
    if (first_right < 0 && tracked_right) first_right = static_cast<int>(i) + 1;
    if (i == 20) {
      EXPECT_NE(r.status(), v1::TRACK_STATUS_OK) << "the carry went unnoticed";
      if (r.status() == v1::TRACK_STATUS_LOST && ok > 0) {
        EXPECT_TRUE(r.has_last_trusted_world_from_cam());
      }
    }
    if (i > 20 && back_after_kidnap < 0 && tracked_right) {
      back_after_kidnap = static_cast<int>(i) - 19;
    }
    // A 10 Hz robot that stands still while it is localizing (waits up to
    // 0.5 s more per frame): on a loaded machine the background search takes
    // seconds, and the run must not drive past the kidnap before it ends.
    std::this_thread::sleep_until(sent + std::chrono::milliseconds(r.localizing() ? 600 : 100));
  }
  stream->Close();
  EXPECT_EQ(wrong_ok, 0);
  EXPECT_GT(localizing_answers, 0);
  EXPECT_GT(ok, 0) << "never OK";
  // The frame counts depend on how long the background searches take, which
  // a loaded test machine stretches (bench/run i measures the tracker's own);
  // here they must come within the run.
  ASSERT_GT(first_right, 0) << "never localized";
  EXPECT_LE(first_right, 20) << "localized only after the kidnap";
  ASSERT_GT(back_after_kidnap, 0) << "never found again after the kidnap";
  RecordProperty("first_right_frame", first_right);
  RecordProperty("frames_to_right_after_kidnap", back_after_kidnap);
  std::printf("right at frame %d; right again %d frames after the kidnap; %d OK\n", first_right,
              back_after_kidnap, ok);
}

}  // namespace
}  // namespace ulysse::testing
