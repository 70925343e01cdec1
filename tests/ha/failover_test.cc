// Failover with real processes on loopback: PostgreSQL, three replicas and
// HAProxy with deploy/haproxy/haproxy.cfg. Eight robots stream through the
// proxy; the replica serving some of them is killed with SIGKILL, five times
// at different moments (restarted in between). Every one of its robots must
// go on through another replica within 5 s (the lease is 2 s), no
// acknowledged frame may be lost or changed (every answer is re-read from
// the store), none answered twice differently, and the track must hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "tests/ha/ha_test_util.h"

namespace ulysse::testing {
namespace {

TEST(HaFailover, KillNineMovesEveryRobotToAnotherReplicaWithinFiveSecondsLosingNothing) {
  constexpr int kRobots = 8;
  constexpr int kKills = 5;
  HaCluster cluster(3, kKeepEveryResult);
  std::vector<std::unique_ptr<Robot>> robots;
  ASSERT_TRUE(StartFleet(cluster, kRobots, &robots));
  StoreReader store(cluster.postgres().uri());

  std::vector<double> failover_s;
  for (int kill = 0; kill < kKills; ++kill) {
    // The replica that serves robot `kill`, and every robot it serves.
    const std::string victim_id = store.Owner(robots[kill % kRobots]->session());
    const int victim = cluster.ReplicaIndex(victim_id);
    ASSERT_GE(victim, 0) << "robot-" << kill % kRobots << " has no owner: '" << victim_id << "'";
    std::vector<Robot*> served;
    for (const auto& r : robots) {
      if (store.Owner(r->session()) == victim_id) served.push_back(r.get());
    }
    const auto killed_at = std::chrono::steady_clock::now();
    const double killed_unix = UnixNow();
    cluster.replica(victim).Kill();
    for (Robot* r : served) {
      std::optional<Robot::Clock::time_point> resumed;
      const auto deadline = killed_at + std::chrono::seconds(20);  // bounded; the assertion is below
      while (!(resumed = r->FirstResultReceivedAfter(killed_unix)) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      ASSERT_TRUE(resumed) << r->session() << " got no answer within 20 s of the kill\n" << cluster.Logs();
      const double seconds = std::chrono::duration<double>(*resumed - killed_at).count();
      failover_s.push_back(seconds);
      EXPECT_LE(seconds, 5.0) << r->session() << " resumed " << seconds << " s after its replica was killed";
      const std::string owner = store.Owner(r->session());
      EXPECT_NE(owner, victim_id) << r->session() << " is still owned by the killed replica";
    }
    std::printf("kill %d: %s served %zu robots\n", kill + 1, victim_id.c_str(), served.size());
    ASSERT_TRUE(cluster.replica(victim).Start());  // same port, same id
    ASSERT_TRUE(cluster.proxy().WaitUp(3, std::chrono::seconds(20)))
        << cluster.proxy().Stats() << "\n" << cluster.Tails();
    std::this_thread::sleep_for(std::chrono::milliseconds(500 + 300 * kill));  // the next kill at another moment
  }
  for (auto& r : robots) r->Stop();
  std::sort(failover_s.begin(), failover_s.end());
  ASSERT_FALSE(failover_s.empty());
  std::printf("failover over %zu robot moves: median %.2f s, max %.2f s\n", failover_s.size(),
              failover_s[failover_s.size() / 2], failover_s.back());
  int64_t reconnects = 0;
  for (const auto& r : robots) reconnects += r->stats().reconnects;
  EXPECT_GE(reconnects, kKills);
  ExpectFleetIntact(robots, store);
}

}  // namespace
}  // namespace ulysse::testing
