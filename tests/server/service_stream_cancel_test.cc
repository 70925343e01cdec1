// Robots whose streams are cancelled while their frames are being answered
// (a failover: the client gives up on a replica that refuses it and opens a
// new call). The server once finished such a call while a worker was about to
// start its next read, and the read then landed in a deleted stream: heap
// corruption and a crash minutes later. Here many streams are cancelled at
// every moment of their life, with frames refused on the workers (unknown
// session) and answered on the gRPC threads, one frame in flight per stream
// so that every answer has a worker start the next read; the server must keep
// serving and stop cleanly.
#include <gtest/gtest.h>
#include <grpcpp/grpcpp.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

TEST(ServiceStreamCancel, StreamsCancelledWhileTheirFramesAreAnsweredLeaveTheServerServing) {
  TempDir dir;
  ServerProcess server(dir.path() / "data", {"--worker-threads", "2", "--max-pending-per-stream", "1"});
  ASSERT_TRUE(server.Start());
  constexpr int kThreads = 6;
  constexpr int kStreamsPerThread = 200;
  std::atomic<int> answers{0}, streams{0};
  std::vector<std::thread> robots;
  for (int t = 0; t < kThreads; ++t) {
    robots.emplace_back([&, t] {
      auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
      auto stub = v1::Localizer::NewStub(channel);
      for (int k = 0; k < kStreamsPerThread; ++k) {
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
        auto stream = stub->Localize(&ctx);
        const int frames = 1 + (k % 6);
        for (int i = 0; i < frames; ++i) {
          v1::Frame f;
          f.set_session_id("nobody-" + std::to_string(t));
          f.set_sequence(i);
          if (!stream->Write(f)) break;
        }
        // Cancel after 0, 1 or 2 answers (never more than were sent):
        // before, while and after the workers answer the frames.
        v1::Localization r;
        const int reads = std::min(k % 3, frames);
        for (int read = 0; read < reads && stream->Read(&r); ++read) answers++;
        ctx.TryCancel();
        stream->Finish();
        streams++;
      }
    });
  }
  for (auto& r : robots) r.join();
  EXPECT_EQ(streams.load(), kThreads * kStreamsPerThread);
  EXPECT_GT(answers.load(), 0) << "frames were answered before their streams were cancelled";

  int status = 0;
  ASSERT_NE(waitpid(server.pid(), &status, WNOHANG), server.pid()) << "the server died:\n" << server.Log();
  Client client(server.Options());
  v1::ListSessionsResponse list;
  EXPECT_TRUE(client.ListSessions(10, "", &list).ok()) << "the server still answers";
  EXPECT_EQ(server.Stop(), 0) << server.Log();
}

}  // namespace
}  // namespace ulysse::testing
