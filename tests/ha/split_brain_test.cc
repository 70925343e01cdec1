// Two replicas made to serve one session at once, bypassing the proxy: the
// one without the lease is refused while the owner lives; when the owner is
// paused (SIGSTOP: a stalled or partitioned replica) the other takes the
// session over once the lease expires, and the paused one, resumed, is
// refused (fenced): the store holds one chain of results, never two.
#include <gtest/gtest.h>

#include <signal.h>

#include "tests/ha/ha_test_util.h"

namespace ulysse::testing {
namespace {

TEST(HaSplitBrain, TwoReplicasOnOneSessionOneIsRefusedAndTheStateNeverForks) {
  HaCluster cluster(2, kKeepEveryResult);
  ASSERT_TRUE(cluster.Start());
  ASSERT_TRUE(CreateFleetSessions(cluster, 1));
  const Sequence& seq = AirlockRun();
  auto frame = [](int64_t k) { return AirlockFrame("robot-0", k); };
  Client a(DirectTo(cluster.replica(0))), b(DirectTo(cluster.replica(1)));
  std::map<int64_t, v1::Localization> answered;  // what the robot was told, by frame

  for (int64_t k = 0; k < 4; ++k) {
    v1::Localization r;
    const grpc::Status s = a.LocalizeFrame(frame(k), &r);
    ASSERT_TRUE(s.ok()) << s.error_message();
    answered[k] = r;
  }
  StoreReader store(cluster.postgres().uri());
  EXPECT_EQ(store.Owner("robot-0"), "replica-1");

  // Replica 2, while replica 1 holds the session: refused, and told who has it.
  v1::Localization refused;
  grpc::Status s = b.LocalizeFrame(frame(4), &refused);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
  EXPECT_NE(s.error_message().find("served by replica 'replica-1'"), std::string::npos) << s.error_message();
  EXPECT_EQ(store.LastSequence("robot-0"), 3);

  // Replica 1 stalls; replica 2 takes over once its lease has run out.
  ASSERT_EQ(kill(cluster.replica(0).pid(), SIGSTOP), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  v1::Localization r4;
  while (!(s = b.LocalizeFrame(frame(4), &r4)).ok() && std::chrono::steady_clock::now() < deadline) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(s.ok()) << s.error_message();
  answered[4] = r4;
  for (int64_t k = 5; k < 7; ++k) {
    v1::Localization r;
    ASSERT_TRUE(b.LocalizeFrame(frame(k), &r).ok());
    answered[k] = r;
  }
  EXPECT_EQ(store.Owner("robot-0"), "replica-2");

  // Replica 1 resumes with its old state (last frame 3) and is sent frame 5
  // again and a new frame 7: both refused, nothing written.
  ASSERT_EQ(kill(cluster.replica(0).pid(), SIGCONT), 0);
  for (int64_t k : {5, 7}) {
    v1::Localization r;
    s = a.LocalizeFrame(frame(k), &r);
    EXPECT_TRUE(s.error_code() == grpc::StatusCode::ABORTED || s.error_code() == grpc::StatusCode::UNAVAILABLE)
        << "frame " << k << " on the replica that lost the session: " << s.error_code() << " " << s.error_message();
  }
  EXPECT_EQ(store.LastSequence("robot-0"), 6);
  EXPECT_EQ(store.Owner("robot-0"), "replica-2");

  // One chain: every stored result is the one its robot was told, 0..6.
  const auto stored = store.Results("robot-0");
  ASSERT_EQ(stored.size(), 7u);
  for (const auto& [k, r] : answered) {
    ASSERT_TRUE(stored.count(k)) << "frame " << k;
    EXPECT_TRUE(SameResult(stored.at(k), r)) << "frame " << k << " stored differently than answered";
  }
  // And the owner goes on from it.
  v1::Localization r7;
  ASSERT_TRUE(b.LocalizeFrame(frame(7), &r7).ok());
  EXPECT_NE(r7.status(), v1::TRACK_STATUS_LOST) << r7.reason();
  const size_t index = PingPongIndex(7, seq.frames.size());
  EXPECT_LT(PositionDistance(cli::ToRigid(r7.world_from_cam()), *cli::GroundTruthAt(seq, seq.frames[index].timestamp)),
            0.05);
}

}  // namespace
}  // namespace ulysse::testing
