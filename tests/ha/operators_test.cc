// Operators with several replicas: GetSession and ListSessions answer from
// any replica, from the store; GetOverlay only from the replica that holds
// the session and has seen a frame since it took it over (frame images stay
// in memory); ResetPose on another replica takes the session over (the old
// owner is fenced) and the reset state is what the next frame follows.
#include <gtest/gtest.h>

#include "tests/ha/ha_test_util.h"

namespace ulysse::testing {
namespace {

TEST(HaOperators, ReadsFromAnyReplicaOverlayFromTheOwnerResetTakesTheSessionOver) {
  HaCluster cluster(2, kKeepEveryResult);
  ASSERT_TRUE(cluster.Start());
  ASSERT_TRUE(CreateFleetSessions(cluster, 2));
  const Sequence& seq = AirlockRun();
  auto frame = [](const std::string& id, int64_t k) { return AirlockFrame(id, k); };
  Client a(DirectTo(cluster.replica(0))), b(DirectTo(cluster.replica(1)));
  for (int64_t k = 0; k < 3; ++k) {
    v1::Localization r;
    ASSERT_TRUE(a.LocalizeFrame(frame("robot-0", k), &r).ok());
  }

  // Reads: the same from both replicas, though only replica 1 processed frames.
  for (Client* c : {&a, &b}) {
    v1::Session s;
    ASSERT_TRUE(c->GetSession("robot-0", &s).ok());
    EXPECT_EQ(s.last_sequence(), 2);
    EXPECT_EQ(s.last().sequence(), 2);
    EXPECT_EQ(s.stats().frames(), 3);
    v1::ListSessionsResponse list;
    ASSERT_TRUE(c->ListSessions(10, "", &list).ok());
    ASSERT_EQ(list.sessions_size(), 2);
    EXPECT_EQ(list.sessions(0).session_id(), "robot-0");
    EXPECT_EQ(list.sessions(0).last_sequence(), 2);
  }
  v1::Session missing;
  EXPECT_EQ(b.GetSession("nobody", &missing).error_code(), grpc::StatusCode::NOT_FOUND);

  // The overlay: from the owner; the other replica says why not.
  v1::Overlay overlay;
  ASSERT_TRUE(a.GetOverlay("robot-0", &overlay).ok());
  EXPECT_EQ(overlay.sequence(), 2);
  grpc::Status s = b.GetOverlay("robot-0", &overlay);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("has seen no frame of it since it last took the session over"), std::string::npos)
      << s.error_message();

  // A reset through replica 2 takes the session from replica 1 at once.
  v1::ResetPoseRequest reset;
  reset.set_session_id("robot-0");
  *reset.mutable_world_from_cam() = cli::ToPose(*cli::GroundTruthAt(seq, seq.frames[3].timestamp));
  v1::Session after;
  ASSERT_TRUE(b.ResetPose(reset, &after).ok());
  EXPECT_EQ(after.reason(), "pose reset by an operator");
  EXPECT_EQ(after.last_sequence(), 2);
  StoreReader store(cluster.postgres().uri());
  EXPECT_EQ(store.Owner("robot-0"), "replica-2");
  v1::Localization r;
  s = a.LocalizeFrame(frame("robot-0", 3), &r);
  EXPECT_TRUE(s.error_code() == grpc::StatusCode::ABORTED || s.error_code() == grpc::StatusCode::UNAVAILABLE)
      << s.error_code() << " " << s.error_message();
  // No frame since replica 2 took it: no overlay yet; after one, there is.
  EXPECT_EQ(b.GetOverlay("robot-0", &overlay).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  ASSERT_TRUE(b.LocalizeFrame(frame("robot-0", 3), &r).ok());
  EXPECT_FALSE(r.replayed());
  EXPECT_NE(r.status(), v1::TRACK_STATUS_LOST) << r.reason();
  ASSERT_TRUE(b.GetOverlay("robot-0", &overlay).ok());
  EXPECT_EQ(overlay.sequence(), 3);
  EXPECT_EQ(store.LastSequence("robot-0"), 3);
}

}  // namespace
}  // namespace ulysse::testing
