// Rolling restart under load: each of three replicas in turn gets SIGTERM
// (drains, releases its leases, exits 0) and is started again, while eight
// robots stream through the proxy. The robots only ever see UNAVAILABLE
// refusals, which RobotStream retries (never delivered), and nothing is lost.
#include <gtest/gtest.h>

#include "tests/ha/ha_test_util.h"

namespace ulysse::testing {
namespace {

TEST(HaRollingRestart, SigtermEachReplicaInTurnRobotsSeeOnlyRetriedUnavailableNothingLost) {
  constexpr int kRobots = 8;
  HaCluster cluster(3, kKeepEveryResult);
  std::vector<std::unique_ptr<Robot>> robots;
  ASSERT_TRUE(StartFleet(cluster, kRobots, &robots));
  for (int i = 0; i < cluster.replicas(); ++i) {
    EXPECT_EQ(cluster.replica(i).Stop(), 0) << "replica " << i + 1 << " did not exit 0 on SIGTERM";
    EXPECT_NE(cluster.replica(i).Log().find("\"event\":\"leases_released\""), std::string::npos);
    ASSERT_TRUE(cluster.replica(i).Start());
    ASSERT_TRUE(cluster.proxy().WaitUp(3, std::chrono::seconds(20))) << cluster.proxy().Stats();
    // Every robot moves on before the next restart.
    size_t most = 0;
    for (const auto& r : robots) most = std::max(most, r->answered());
    ASSERT_TRUE(WaitAnswers(robots, most + 5, std::chrono::seconds(30))) << cluster.Logs();
  }
  for (auto& r : robots) r->Stop();
  int64_t retried = 0;
  for (const auto& r : robots) retried += r->stats().reconnects;
  EXPECT_GE(retried, 1);  // the robots of each stopped replica reconnected
  StoreReader store(cluster.postgres().uri());
  ExpectFleetIntact(robots, store);
}

}  // namespace
}  // namespace ulysse::testing
