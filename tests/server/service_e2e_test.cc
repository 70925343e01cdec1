// End to end over loopback: the real ulysse-server, a simulated airlock run
// streamed through the client library, sequence-number semantics, overlays,
// and 8 robots in parallel whose results must not mix.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <mutex>
#include <thread>

#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = &AirlockRun();
    server_ = std::make_unique<ServerProcess>(dir_.path() / "data", std::vector<std::string>{"--history-size", "6"});
    ASSERT_TRUE(server_->Start());
    client_ = std::make_unique<Client>(server_->Options());
    v1::Model model;
    ASSERT_TRUE(client_->UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model).ok());
    model_id_ = model.model_id();
  }
  void TearDown() override { EXPECT_EQ(server_->Stop(), 0) << server_->Log(); }

  TempDir dir_;
  const Sequence* seq_ = nullptr;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> client_;
  std::string model_id_;
};

TEST_F(ServiceTest, HealthIsServing) {
  bool serving = false;
  ASSERT_TRUE(client_->Health("", &serving).ok());
  EXPECT_TRUE(serving);
  ASSERT_TRUE(client_->Health("ulysse.v1.Localizer", &serving).ok());
  EXPECT_TRUE(serving);
}

TEST_F(ServiceTest, UploadIsIdempotentByContent) {
  v1::Model again;
  ASSERT_TRUE(client_->UploadModel(ModelRequestFromFile(seq_->model_path.string()), &again).ok());
  EXPECT_EQ(again.model_id(), model_id_);
  EXPECT_TRUE(again.already_existed());
  EXPECT_EQ(again.edge_count(), static_cast<int>(seq_->model.edges.size()));
  EXPECT_EQ(again.model_id().rfind("sha256:", 0), 0u);
}

TEST_F(ServiceTest, StreamedRunIsAccurate) {
  v1::Session session;
  ASSERT_TRUE(client_->CreateSession(SessionFor(*seq_, "robot-1", model_id_), &session).ok());
  EXPECT_EQ(session.last_sequence(), -1);
  const int n = static_cast<int>(seq_->frames.size());
  std::vector<v1::Frame> frames;
  for (int i = 0; i < n; ++i) frames.push_back(FrameOf(*seq_, "robot-1", i, i));
  const std::vector<v1::Localization> results = StreamFrames(*client_, std::move(frames), std::chrono::seconds(30));
  ASSERT_EQ(static_cast<int>(results.size()), n) << "frame " << results.size() << " unanswered";
  int ok = 0;
  double sum_t = 0;
  for (int i = 0; i < n; ++i) {
    const v1::Localization& r = results[i];
    ASSERT_FALSE(r.has_error()) << r.error().message();
    EXPECT_EQ(r.sequence(), i);
    EXPECT_EQ(r.session_id(), "robot-1");
    EXPECT_FALSE(r.replayed());
    EXPECT_EQ(r.covariance_size(), 36);
    EXPECT_GE(r.server_reply_unix_s(), r.server_receive_unix_s());
    ok += r.status() == v1::TRACK_STATUS_OK;
    const StampedPose* gt = TruthAt(*seq_, seq_->frames[i].timestamp);
    ASSERT_NE(gt, nullptr);
    const double t = PositionDistance(FromPose(r.world_from_cam()), gt->pose);
    sum_t += t;
    EXPECT_LT(t, 0.10) << "frame " << i;
    EXPECT_LT(RotationDistanceDeg(FromPose(r.world_from_cam()), gt->pose), 2.0) << "frame " << i;
  }
  EXPECT_GE(ok, n * 3 / 4);
  EXPECT_LT(sum_t / n, 0.05);
  ASSERT_TRUE(client_->GetSession("robot-1", &session).ok());
  EXPECT_EQ(session.last_sequence(), n - 1);
  EXPECT_EQ(session.stats().frames(), n);
  EXPECT_EQ(session.last().sequence(), n - 1);

  v1::Overlay overlay;
  ASSERT_TRUE(client_->GetOverlay("robot-1", &overlay).ok());
  EXPECT_EQ(overlay.sequence(), n - 1);
  const cv::Mat png = cv::imdecode(std::vector<unsigned char>(overlay.png().begin(), overlay.png().end()),
                                   cv::IMREAD_COLOR);
  EXPECT_EQ(png.cols, seq_->camera.width);
  EXPECT_EQ(png.rows, seq_->camera.height);
}

TEST_F(ServiceTest, SequenceNumbersMakeRetriesSafe) {
  v1::Session session;
  ASSERT_TRUE(client_->CreateSession(SessionFor(*seq_, "robot-2", model_id_), &session).ok());
  std::vector<v1::Localization> first;
  for (int i = 0; i < 8; ++i) {
    v1::Localization r;
    ASSERT_TRUE(client_->LocalizeFrame(FrameOf(*seq_, "robot-2", i, i), &r).ok());
    first.push_back(r);
  }
  ASSERT_TRUE(client_->GetSession("robot-2", &session).ok());
  const std::string before = session.SerializeAsString();

  // A resend gets the stored result and changes nothing.
  v1::Localization again;
  ASSERT_TRUE(client_->LocalizeFrame(FrameOf(*seq_, "robot-2", 5, 5), &again).ok());
  EXPECT_TRUE(again.replayed());
  EXPECT_EQ(again.world_from_cam().SerializeAsString(), first[5].world_from_cam().SerializeAsString());
  // Even with other content: the number decides.
  ASSERT_TRUE(client_->LocalizeFrame(FrameOf(*seq_, "robot-2", 0, 7), &again).ok());
  EXPECT_TRUE(again.replayed());
  EXPECT_EQ(again.world_from_cam().SerializeAsString(), first[7].world_from_cam().SerializeAsString());
  ASSERT_TRUE(client_->GetSession("robot-2", &session).ok());
  EXPECT_EQ(session.SerializeAsString(), before);

  // Older than the history (6 results kept): refused with a clear status.
  v1::Localization old;
  grpc::Status s = client_->LocalizeFrame(FrameOf(*seq_, "robot-2", 1, 1), &old);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::OUT_OF_RANGE);
  EXPECT_NE(s.error_message().find("older than the last processed frame 7"), std::string::npos) << s.error_message();

  // Gaps are allowed; a skipped number cannot come later.
  v1::Localization gap;
  ASSERT_TRUE(client_->LocalizeFrame(FrameOf(*seq_, "robot-2", 8, 12), &gap).ok());
  EXPECT_FALSE(gap.replayed());
  s = client_->LocalizeFrame(FrameOf(*seq_, "robot-2", 9, 10), &old);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::OUT_OF_RANGE);
  ASSERT_TRUE(client_->GetSession("robot-2", &session).ok());
  EXPECT_EQ(session.last_sequence(), 12);
  EXPECT_EQ(session.stats().frames(), 9);
}

TEST_F(ServiceTest, EightRobotsInParallelDoNotMix) {
  // Even robots drive the run forwards, odd ones backwards (from the last
  // frame's true pose): a mixed-up session would be far off its truth.
  constexpr int kRobots = 8;
  const int n = static_cast<int>(seq_->frames.size());
  for (int k = 0; k < kRobots; ++k) {
    auto request = SessionFor(*seq_, "robot-" + std::to_string(k), model_id_);
    if (k % 2 == 1) {
      *request.mutable_initial_world_from_cam() = ToPose(TruthAt(*seq_, seq_->frames.back().timestamp)->pose);
    }
    v1::Session s;
    ASSERT_TRUE(client_->CreateSession(request, &s).ok());
  }
  std::vector<std::vector<v1::Localization>> results(kRobots);
  std::vector<std::thread> threads;
  for (int k = 0; k < kRobots; ++k) {
    threads.emplace_back([&, k] {
      Client client(server_->Options());
      const std::string id = "robot-" + std::to_string(k);
      std::vector<v1::Frame> frames;
      for (int i = 0; i < n; ++i) {
        const int index = k % 2 == 0 ? i : n - 1 - i;
        frames.push_back(FrameOf(*seq_, id, index, i));
        frames.back().clear_odometry();  // backwards odometry is not in the run: constant velocity
      }
      results[k] = StreamFrames(client, std::move(frames));
    });
  }
  for (auto& t : threads) t.join();
  for (int k = 0; k < kRobots; ++k) {
    ASSERT_EQ(static_cast<int>(results[k].size()), n) << "robot " << k;
    double sum_t = 0;
    for (int i = 0; i < n; ++i) {
      const v1::Localization& r = results[k][i];
      ASSERT_FALSE(r.has_error()) << r.error().message();
      EXPECT_EQ(r.session_id(), "robot-" + std::to_string(k));
      EXPECT_EQ(r.sequence(), i);
      const int index = k % 2 == 0 ? i : n - 1 - i;
      sum_t += PositionDistance(FromPose(r.world_from_cam()), TruthAt(*seq_, seq_->frames[index].timestamp)->pose);
    }
    EXPECT_LT(sum_t / n, 0.05) << "robot " << k;
  }
  v1::ListSessionsResponse page;
  ASSERT_TRUE(client_->ListSessions(3, "", &page).ok());
  EXPECT_EQ(page.sessions_size(), 3);
  EXPECT_FALSE(page.next_page_token().empty());
  int listed = page.sessions_size();
  while (!page.next_page_token().empty()) {
    const std::string token = page.next_page_token();
    page.Clear();
    ASSERT_TRUE(client_->ListSessions(3, token, &page).ok());
    listed += page.sessions_size();
  }
  EXPECT_EQ(listed, kRobots);
}


TEST_F(ServiceTest, ResultCallbackGetsEveryResultInOrder) {
  // RobotStreamOptions::on_result (the replay client's path): every result
  // comes to the callback, in order, none to Next, and all of them have been
  // handed over once Close returns.
  v1::Session session;
  ASSERT_TRUE(client_->CreateSession(SessionFor(*seq_, "callback-robot", model_id_), &session).ok());
  std::mutex mutex;
  std::vector<v1::Localization> results;
  RobotStreamOptions options;
  options.max_in_flight = 3;
  options.on_result = [&](v1::Localization r) {
    std::lock_guard lock(mutex);
    results.push_back(std::move(r));
  };
  auto stream = client_->OpenRobotStream(options);
  const int n = static_cast<int>(seq_->frames.size());
  for (int i = 0; i < n; ++i) ASSERT_TRUE(stream->Send(FrameOf(*seq_, "callback-robot", i, i)));
  EXPECT_TRUE(stream->WaitAnswered(std::chrono::seconds(60)));
  v1::Localization queued;
  EXPECT_FALSE(stream->Next(&queued, std::chrono::milliseconds(50)));
  EXPECT_EQ(stream->stats().answered, n);
  stream->Close();
  ASSERT_EQ(static_cast<int>(results.size()), n);
  for (int i = 0; i < n; ++i) {
    ASSERT_FALSE(results[i].has_error()) << results[i].error().message();
    EXPECT_EQ(results[i].sequence(), i);
    EXPECT_LT(PositionDistance(FromPose(results[i].world_from_cam()), TruthAt(*seq_, seq_->frames[i].timestamp)->pose),
              0.05)
        << "frame " << i;
  }
}

}  // namespace
}  // namespace ulysse::testing
