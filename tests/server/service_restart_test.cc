// Durability over loopback: kill -9 mid-stream, restart, resume with nothing
// acknowledged lost (the RobotStream resends; resent frames come back from
// the store); SIGTERM finishes in-flight frames and exits 0.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <thread>

#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

TEST(ServiceRestart, KillNineMidStreamLosesNothingAcknowledged) {
  const Sequence& seq = AirlockRun();
  const int n = static_cast<int>(seq.frames.size());
  TempDir dir;
  ServerProcess server(dir.path() / "data");
  ASSERT_TRUE(server.Start());
  Client client(server.Options());
  v1::Model model;
  ASSERT_TRUE(client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
  v1::Session session;
  ASSERT_TRUE(client.CreateSession(SessionFor(seq, "robot-k", model.model_id()), &session).ok());

  RobotStreamOptions options;
  options.max_in_flight = 4;
  auto stream = client.OpenRobotStream(options);
  std::map<int64_t, v1::Localization> acknowledged;  // sequence -> first result seen
  std::map<int64_t, int> answers;
  std::thread sender([&] {
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(stream->Send(FrameOf(seq, "robot-k", i, i)));
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  });
  // Kill after the first few answers, while frames are in flight.
  while (static_cast<int>(acknowledged.size()) < 4) {
    v1::Localization r;
    ASSERT_TRUE(stream->Next(&r, std::chrono::seconds(30)));
    ASSERT_FALSE(r.has_error()) << r.error().message();
    acknowledged.emplace(r.sequence(), r);
    answers[r.sequence()]++;
  }
  server.Kill();
  const int64_t acked_before_kill = acknowledged.rbegin()->first;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(server.Start());  // same data dir, same port

  while (static_cast<int>(acknowledged.size()) < n) {
    v1::Localization r;
    ASSERT_TRUE(stream->Next(&r, std::chrono::seconds(30))) << "answered " << acknowledged.size() << "/" << n;
    ASSERT_FALSE(r.has_error()) << r.error().message();
    answers[r.sequence()]++;
    acknowledged.emplace(r.sequence(), r);
  }
  sender.join();
  const RobotStreamStats stats = stream->stats();
  stream->Close();
  EXPECT_GE(stats.reconnects, 1);
  for (int i = 0; i < n; ++i) EXPECT_EQ(answers[i], 1) << "frame " << i << " answered " << answers[i] << " times";

  // The store has the last acknowledged frame; resends are answered from it.
  Client after(server.Options());
  ASSERT_TRUE(after.GetSession("robot-k", &session).ok());
  EXPECT_EQ(session.last_sequence(), n - 1);
  EXPECT_EQ(session.stats().frames(), n);
  for (int64_t s = std::max<int64_t>(0, n - 5); s < n; ++s) {
    v1::Localization r;
    ASSERT_TRUE(after.LocalizeFrame(FrameOf(seq, "robot-k", s, s), &r).ok());
    EXPECT_TRUE(r.replayed());
    EXPECT_EQ(r.world_from_cam().SerializeAsString(), acknowledged[s].world_from_cam().SerializeAsString());
  }
  EXPECT_GE(acked_before_kill, 3);
  EXPECT_EQ(server.Stop(), 0);
}

TEST(ServiceRestart, StateSurvivesAKillBetweenFrames) {
  const Sequence& seq = AirlockRun();
  TempDir dir;
  ServerProcess server(dir.path() / "data");
  ASSERT_TRUE(server.Start());
  Client client(server.Options());
  v1::Model model;
  ASSERT_TRUE(client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
  v1::Session session;
  ASSERT_TRUE(client.CreateSession(SessionFor(seq, "robot-s", model.model_id()), &session).ok());
  v1::Localization r5;
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(client.LocalizeFrame(FrameOf(seq, "robot-s", i, i), &r5).ok());
  ASSERT_TRUE(client.GetSession("robot-s", &session).ok());
  const std::string pose_before = session.world_from_cam().SerializeAsString();
  server.Kill();
  ASSERT_TRUE(server.Start());
  Client again(server.Options());
  v1::Session restored;
  const grpc::Status got = again.GetSession("robot-s", &restored);
  ASSERT_TRUE(got.ok()) << got.error_code() << " " << got.error_message() << "\n" << server.Log();
  EXPECT_EQ(restored.last_sequence(), 5);
  EXPECT_EQ(restored.world_from_cam().SerializeAsString(), pose_before);
  EXPECT_EQ(restored.last().sequence(), 5);
  // The tracker resumes from the stored state: the next frame is tracked.
  v1::Localization r6;
  ASSERT_TRUE(again.LocalizeFrame(FrameOf(seq, "robot-s", 6, 6), &r6).ok());
  EXPECT_NE(r6.status(), v1::TRACK_STATUS_LOST) << r6.reason();
  EXPECT_LT(PositionDistance(FromPose(r6.world_from_cam()), TruthAt(seq, seq.frames[6].timestamp)->pose), 0.1);
  EXPECT_EQ(server.Stop(), 0);
}

TEST(ServiceRestart, SigtermFinishesInFlightFramesAndExitsZero) {
  const Sequence& seq = AirlockRun();
  const int n = static_cast<int>(seq.frames.size());
  TempDir dir;
  ServerProcess server(dir.path() / "data", {"--shutdown-grace-s", "10"});
  ASSERT_TRUE(server.Start());
  Client client(server.Options());
  v1::Model model;
  ASSERT_TRUE(client.UploadModel(ModelRequestFromFile(seq.model_path.string()), &model).ok());
  v1::Session session;
  ASSERT_TRUE(client.CreateSession(SessionFor(seq, "robot-t", model.model_id()), &session).ok());

  // A raw stream (no reconnection) with every frame written at once.
  grpc::ClientContext context;
  client.Prepare(&context, false);
  auto rw = client.stub().Localize(&context);
  for (int i = 0; i < n; ++i) ASSERT_TRUE(rw->Write(FrameOf(seq, "robot-t", i, i)));
  v1::Localization first;
  ASSERT_TRUE(rw->Read(&first));  // the server is busy with the rest
  const auto t0 = std::chrono::steady_clock::now();
  kill(server.pid(), SIGTERM);
  int64_t last_answered = first.sequence();
  v1::Localization r;
  while (rw->Read(&r)) {
    if (!r.has_error()) last_answered = r.sequence();
  }
  const grpc::Status end = rw->Finish();
  const int code = server.Stop(std::chrono::seconds(15));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 0) << server.Log();
  EXPECT_LT(seconds, 12.0);
  EXPECT_TRUE(end.ok() || end.error_code() == grpc::StatusCode::UNAVAILABLE) << end.error_message();
  EXPECT_NE(server.Log().find("\"event\":\"shutdown_done\""), std::string::npos);

  // Every answered frame is durable.
  ASSERT_TRUE(server.Start());
  Client again(server.Options());
  ASSERT_TRUE(again.GetSession("robot-t", &session).ok());
  EXPECT_GE(session.last_sequence(), last_answered);
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace ulysse::testing
