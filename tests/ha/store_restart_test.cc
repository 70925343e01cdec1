// PostgreSQL restarted under load: while it is down the replicas refuse
// frames with UNAVAILABLE (RobotStream retries them), they reconnect by
// themselves when it is back, and nothing acknowledged is lost.
#include <gtest/gtest.h>

#include "tests/ha/ha_test_util.h"

namespace ulysse::testing {
namespace {

TEST(HaStoreRestart, PostgresRestartedUnderLoadRefusesWhileDownRecoversByItselfLosesNothing) {
  constexpr int kRobots = 4;
  HaCluster cluster(3, kKeepEveryResult);
  std::vector<std::unique_ptr<Robot>> robots;
  ASSERT_TRUE(StartFleet(cluster, kRobots, &robots));

  int64_t refused_before = 0;
  for (const auto& r : robots) refused_before += r->stats().refused_retried;
  cluster.postgres().Stop();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  int64_t refused_while_down = 0;
  for (const auto& r : robots) refused_while_down += r->stats().refused_retried;
  EXPECT_GT(refused_while_down, refused_before) << "no frame was refused while the store was down";
  ASSERT_TRUE(cluster.postgres().Start());

  size_t most = 0;
  for (const auto& r : robots) most = std::max(most, r->answered());
  ASSERT_TRUE(WaitAnswers(robots, most + 10, std::chrono::seconds(30))) << cluster.Logs();
  for (auto& r : robots) r->Stop();
  const std::string logs = cluster.Logs();
  EXPECT_NE(logs.find("\"event\":\"store_lost\""), std::string::npos);
  EXPECT_NE(logs.find("\"event\":\"store_back\""), std::string::npos);
  StoreReader store(cluster.postgres().uri());
  ExpectFleetIntact(robots, store);
}

}  // namespace
}  // namespace ulysse::testing
